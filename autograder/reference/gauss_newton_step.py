import numpy as np

from kinlib.assignment import gauss_newton_step as _stub

from ._spec import specified_by


@specified_by(_stub)
def gauss_newton_step(J, r):
    J = np.asarray(J, dtype=float)
    r = np.asarray(r, dtype=float)
    if J.ndim != 2:
        raise ValueError(f"gauss_newton_step: J must be a 2-D array, got shape {J.shape}")
    if r.shape != (J.shape[0],):
        raise ValueError(f"gauss_newton_step: r must have shape ({J.shape[0]},), got {r.shape}")
    # lstsq gives the least-norm least-squares solution, rank deficient or not.
    return np.linalg.lstsq(J, -r, rcond=None)[0]
