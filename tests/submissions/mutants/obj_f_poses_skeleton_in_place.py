"""target: end_effectors_objective_and_gradient. f and grad_f pose the caller's skeleton in place (bone.xzx = A[3i:3i+3]) instead of posing a copy."""
import numpy as np


def end_effectors_objective_and_gradient(skeleton, b, xb0):
    b = np.asarray(b, dtype=int).reshape(-1)
    targets = np.array(xb0, dtype=float).reshape(-1)
    low = np.concatenate([bone.xzx_min for bone in skeleton])
    high = np.concatenate([bone.xzx_max for bone in skeleton])

    def pose(A):
        A = np.asarray(A, dtype=float)
        for i, bone in enumerate(skeleton):
            bone.xzx = A[3 * i:3 * i + 3].copy()
        return skeleton

    def f(A):
        x = transformed_tips(pose(A), b)
        return float(np.sum((x - targets) ** 2))

    def grad_f(A):
        posed = pose(A)
        x = transformed_tips(posed, b)
        J = kinematics_jacobian(posed, b)
        return 2.0 * (J.T @ (x - targets))

    def proj_z(A):
        return np.minimum(np.maximum(np.array(A, dtype=float), low), high)

    return f, grad_f, proj_z
