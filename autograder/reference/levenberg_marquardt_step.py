import numpy as np

from kinlib.assignment import levenberg_marquardt_step as _stub

from ._spec import specified_by


@specified_by(_stub)
def levenberg_marquardt_step(J, r, damping):
    J = np.asarray(J, dtype=float)
    r = np.asarray(r, dtype=float)
    if J.ndim != 2:
        raise ValueError(f"levenberg_marquardt_step: J must be a 2-D array, got shape {J.shape}")
    if r.shape != (J.shape[0],):
        raise ValueError(f"levenberg_marquardt_step: r must have shape ({J.shape[0]},), got {r.shape}")
    if not (np.isfinite(damping) and damping > 0):
        raise ValueError(f"levenberg_marquardt_step: damping must be finite and > 0, got {damping}")
    # (JᵀJ + λI) dz = -Jᵀr are the normal equations of min ||J dz + r||² + λ||dz||²:
    # solving that least-squares problem avoids squaring J's condition number.
    n = J.shape[1]
    stacked = np.vstack([J, np.sqrt(damping) * np.eye(n)])
    return np.linalg.lstsq(stacked, np.concatenate([-r, np.zeros(n)]), rcond=None)[0]
