import numpy as np

from kinlib.assignment import line_search as _stub
from kinlib.assignment.line_search import MAX_HALVINGS

from ._spec import specified_by


@specified_by(_stub)
def line_search(f, proj_z, z, dz, max_step):
    z = np.asarray(z, dtype=float)
    dz = np.asarray(dz, dtype=float)
    energy = f(z)
    sigma = float(max_step)
    for _ in range(MAX_HALVINGS + 1):
        if f(proj_z(z + sigma * dz)) < energy:
            return sigma
        sigma /= 2
    return 0.0
