"""target: line_search. Steps with an in-place update (trial = z; trial += sigma dz), which moves the caller's z, so later trials start from the moved point."""


def line_search(f, proj_z, z, dz, max_step):
    f0 = f(z)
    sigma = max_step
    for _ in range(65):
        trial = z
        trial += sigma * dz
        if f(proj_z(trial)) < f0:
            return sigma
        sigma = sigma / 2
    return 0.0
