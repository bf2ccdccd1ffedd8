"""target: line_search. Caps the halvings at 40 instead of 64 (the spec allows any cap from 30 to 100)."""


def line_search(f, proj_z, z, dz, max_step):
    f0 = f(z)
    sigma = float(max_step)
    for _ in range(40 + 1):
        if f(proj_z(z + sigma * dz)) < f0:
            return sigma
        sigma /= 2
    return 0.0
