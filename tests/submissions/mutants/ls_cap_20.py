"""target: line_search. Gives up after 20 halvings, fewer than the 30 the spec requires at least, so steps below max_step / 2^20 are never found."""


def line_search(f, proj_z, z, dz, max_step):
    f0 = f(z)
    sigma = max_step
    for _ in range(21):
        if f(proj_z(z + sigma * dz)) < f0:
            return sigma
        sigma = sigma / 2
    return 0.0
