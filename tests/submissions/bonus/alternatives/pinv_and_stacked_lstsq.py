"""target: levenberg_marquardt_step. Both steps another way: the pseudo-inverse for Gauss-Newton, the stacked least-squares problem [J; √λ I] dz ≈ [-r; 0] for Levenberg-Marquardt."""
import numpy as np


def gauss_newton_step(J, r):
    J, r = np.asarray(J, dtype=float), np.asarray(r, dtype=float)
    if J.ndim != 2 or len(r) != len(J) or r.ndim != 1:
        raise ValueError("gauss_newton_step: r needs one entry per row of J")
    return -(np.linalg.pinv(J) @ r)


def levenberg_marquardt_step(J, r, damping):
    J, r = np.asarray(J, dtype=float), np.asarray(r, dtype=float)
    if J.ndim != 2 or r.ndim != 1 or len(r) != len(J):
        raise ValueError("levenberg_marquardt_step: r needs one entry per row of J")
    if not damping > 0 or not np.isfinite(damping):
        raise ValueError("levenberg_marquardt_step: damping must be a finite number > 0")
    n = J.shape[1]
    stacked = np.vstack([J, np.sqrt(damping) * np.eye(n)])
    return np.linalg.lstsq(stacked, np.concatenate([-r, np.zeros(n)]), rcond=None)[0]
