"""target: projected_gradient_descent. Starts each line search at max_step = 1 instead of 10000."""
import numpy as np


def projected_gradient_descent(f, grad_f, proj_z, max_iters, z):
    z = np.array(z, dtype=float)
    for _ in range(max_iters):
        dz = -np.array(grad_f(z), dtype=float)
        if np.all(dz == 0):
            break
        sigma = line_search(f, proj_z, z, dz, 1.0)
        if sigma == 0:
            break
        z = proj_z(z + sigma * dz)
    return z
