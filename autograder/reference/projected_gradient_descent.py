import numpy as np

from kinlib.assignment import projected_gradient_descent as _stub

from ._spec import specified_by
from .line_search import line_search

MAX_STEP = 10000


@specified_by(_stub)
def projected_gradient_descent(f, grad_f, proj_z, max_iters, z):
    z = np.array(z, dtype=float)
    for _ in range(max_iters):
        dz = -np.asarray(grad_f(z), dtype=float)
        if not np.any(dz):
            break
        sigma = line_search(f, proj_z, z, dz, MAX_STEP)
        if sigma == 0:
            break
        z = proj_z(z + sigma * dz)
    return z
