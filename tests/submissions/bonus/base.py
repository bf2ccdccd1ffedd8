"""A correct solution of the two bonus functions (notebook 08).

The bonus corpus (tests/grader/test_bonus.py) patches this text like the assignment
functions' corpus patches base_solution.py: mutants/ are FIND/REPLACE
patches (one bug each), alternatives/ are snippets appended to it.
"""
import numpy as np


def gauss_newton_step(J, r):
    J = np.asarray(J, dtype=float)
    r = np.asarray(r, dtype=float)
    if J.ndim != 2 or r.shape != (J.shape[0],):
        raise ValueError(f"gauss_newton_step: J {J.shape} and r {r.shape} do not match")
    return np.linalg.lstsq(J, -r, rcond=None)[0]


def levenberg_marquardt_step(J, r, damping):
    J = np.asarray(J, dtype=float)
    r = np.asarray(r, dtype=float)
    if J.ndim != 2 or r.shape != (J.shape[0],):
        raise ValueError(f"levenberg_marquardt_step: J {J.shape} and r {r.shape} do not match")
    if not (np.isfinite(damping) and damping > 0):
        raise ValueError(f"levenberg_marquardt_step: damping must be > 0, got {damping}")
    A = J.T @ J + damping * np.eye(J.shape[1])
    return np.linalg.solve(A, -J.T @ r)
