"""target: projected_gradient_descent. Uses a fixed step sigma = 0.1 instead of line_search."""
import numpy as np


def projected_gradient_descent(f, grad_f, proj_z, max_iters, z):
    z = np.array(z, dtype=float)
    for _ in range(max_iters):
        dz = -np.array(grad_f(z), dtype=float)
        if np.all(dz == 0):
            break
        z = proj_z(z + 0.1 * dz)
    return z
