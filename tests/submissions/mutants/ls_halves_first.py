"""target: line_search. Halves the step before the first test, so max_step itself is never tried (it starts at max_step / 2)."""


def line_search(f, proj_z, z, dz, max_step):
    f0 = f(z)
    sigma = max_step
    for _ in range(65):
        sigma = sigma / 2
        if f(proj_z(z + sigma * dz)) < f0:
            return sigma
    return 0.0
