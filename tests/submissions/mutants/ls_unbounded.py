"""target: line_search. Halves with no cap (while loop): returns only once f is lower, so it never returns on an uphill or flat direction."""
FIND = """    halvings = 0
    while halvings <= HALVINGS:
        if f(proj_z(z + sigma * dz)) < f0:
            return sigma
        sigma = sigma / 2
        halvings += 1
    return 0.0"""
REPLACE = """    while f(proj_z(z + sigma * dz)) >= f0:
        sigma = sigma / 2
    return sigma"""
