"""target: line_search. Halves with no cap (while loop): returns only once f is lower, so it never returns on an uphill or flat direction."""


def line_search(f, proj_z, z, dz, max_step):
    f0 = f(z)
    sigma = max_step
    while f(proj_z(z + sigma * dz)) >= f0:
        sigma = sigma / 2
    return sigma
