"""target: line_search. Accepts a step when f(proj_z(z + sigma dz)) <= f(z), not only when it is strictly lower."""


def line_search(f, proj_z, z, dz, max_step):
    f0 = f(z)
    sigma = max_step
    for _ in range(65):
        if f(proj_z(z + sigma * dz)) <= f0:
            return sigma
        sigma = sigma / 2
    return 0.0
