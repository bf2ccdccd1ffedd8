"""target: projected_gradient_descent. Never copies z: with 0 iterations, or when it stops at once, it returns the caller's array itself instead of a new one."""
import numpy as np


def projected_gradient_descent(f, grad_f, proj_z, max_iters, z):
    for _ in range(max_iters):
        dz = -np.asarray(grad_f(z), dtype=float)
        if np.all(dz == 0):
            break
        sigma = line_search(f, proj_z, z, dz, 10000)
        if sigma == 0:
            break
        z = proj_z(z + sigma * dz)
    return z
