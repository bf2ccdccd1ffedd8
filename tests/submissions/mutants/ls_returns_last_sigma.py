"""target: line_search. When no step lowers f it returns the last (tiny, non-descending) sigma, max_step / 2^65, instead of 0.0."""


def line_search(f, proj_z, z, dz, max_step):
    f0 = f(z)
    sigma = max_step
    for _ in range(65):
        if f(proj_z(z + sigma * dz)) < f0:
            return sigma
        sigma = sigma / 2
    return sigma
