"""target: line_search. Caps the halvings at 100 instead of 64 (the spec allows any cap from 30 to 100): tries max_step / 2^k for k = 0..100."""


def line_search(f, proj_z, z, dz, max_step):
    f0 = f(z)
    sigma = float(max_step)
    for _ in range(100 + 1):
        if f(proj_z(z + sigma * dz)) < f0:
            return sigma
        sigma /= 2
    return 0.0
