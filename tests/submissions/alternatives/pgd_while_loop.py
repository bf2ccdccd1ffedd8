"""target: projected_gradient_descent. A while loop with an explicit counter and np.copy, stopping with the same two conditions."""
import numpy as np


def projected_gradient_descent(f, grad_f, proj_z, max_iters, z):
    z = np.copy(np.asarray(z, dtype=float))
    done = 0
    while done < max_iters:
        step = -np.asarray(grad_f(z), dtype=float)
        if not step.any():
            return z
        sigma = line_search(f, proj_z, z, step, 10000)
        if sigma == 0:
            return z
        z = proj_z(z + sigma * step)
        done += 1
    return z
