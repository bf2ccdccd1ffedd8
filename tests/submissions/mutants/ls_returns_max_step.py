"""target: line_search. Searches correctly but returns max_step (the wrong variable) whatever step it found."""


def line_search(f, proj_z, z, dz, max_step):
    f0 = f(z)
    sigma = max_step
    for _ in range(65):
        if f(proj_z(z + sigma * dz)) < f0:
            break
        sigma = sigma / 2
    return max_step
