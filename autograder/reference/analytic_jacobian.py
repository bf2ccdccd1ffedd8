"""The exact Jacobian of ``transformed_tips``: not an assignment function, but
the reference both sides use: the lab's Gauss-Newton and Levenberg-Marquardt
(``autograder.lab.solvers``, ``autograder.lab.jacobians``) and the grader's
gauss_newton_step case on the lamp (``autograder.grader.cases``).

Units are length per degree, as in the assignment.

The derivation is in ``autograder/lab/jacobians.py`` (the Jacobian four ways).
"""
import numpy as np

from .euler_angles_to_transform import euler_angles_to_transform
from .forward_kinematics import forward_kinematics

DEGREE = np.pi / 180
K_X = np.array([[0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 0]], dtype=float)
K_Z = np.array([[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]], dtype=float)


def _axis_rotations(xzx):
    t1, t2, t3 = xzx
    return (euler_angles_to_transform([t1, 0, 0]),
            euler_angles_to_transform([0, t2, 0]),
            euler_angles_to_transform([t3, 0, 0]))


def rotation_derivatives(xzx) -> np.ndarray:
    """(3, 4, 4): ∂R/∂θ1, ∂R/∂θ2, ∂R/∂θ3 of ``R = Rx(θ3) Rz(θ2) Rx(θ1)``, per degree."""
    x1, z2, x3 = _axis_rotations(xzx)
    return DEGREE * np.array([x3 @ z2 @ x1 @ K_X, x3 @ z2 @ K_Z @ x1, K_X @ x3 @ z2 @ x1])


def _ancestors(skeleton, b):
    chain, j = [], b
    while j != -1:
        chain.append(j)
        j = skeleton[j].parent_index
    return chain


def analytic_jacobian(skeleton, b) -> np.ndarray:
    """(3k, 3m) exact Jacobian of ``transformed_tips(skeleton, b)``."""
    b = np.asarray(b, dtype=int).reshape(-1)
    m = len(skeleton)
    T = forward_kinematics(skeleton)
    J = np.zeros((3 * b.size, 3 * m))
    for row, effector in enumerate(b):
        bone = skeleton[effector]
        x = T[effector] @ bone.rest_T @ [bone.length, 0, 0, 1]
        for j in _ancestors(skeleton, effector):
            joint = skeleton[j]
            parent = np.eye(4) if joint.parent_index == -1 else T[joint.parent_index]
            P = parent @ joint.rest_T
            back = np.linalg.solve(joint.rest_T, np.linalg.solve(T[j], x))   # Q_j T_j⁻¹ x
            for k, dR in enumerate(rotation_derivatives(joint.xzx)):
                J[3 * row:3 * row + 3, 3 * j + k] = (P @ dR @ back)[:3]
    return J
