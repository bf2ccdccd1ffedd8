"""target: line_search. Tests f(z + sigma dz) without proj_z, so steps that only look good outside the limits are accepted, and good projected steps are missed."""


def line_search(f, proj_z, z, dz, max_step):
    f0 = f(z)
    sigma = max_step
    for _ in range(65):
        if f(z + sigma * dz) < f0:
            return sigma
        sigma = sigma / 2
    return 0.0
