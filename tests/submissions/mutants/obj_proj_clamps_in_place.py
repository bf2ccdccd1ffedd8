"""target: end_effectors_objective_and_gradient. proj_z clamps A in place (np.clip(A, low, high, out=A)) and returns A itself, changing the caller's array."""
import numpy as np


def end_effectors_objective_and_gradient(skeleton, b, xb0):
    skeleton = copy_skeleton_at(skeleton, np.zeros(3 * len(skeleton)))
    b = np.asarray(b, dtype=int).reshape(-1)
    targets = np.array(xb0, dtype=float).reshape(-1)
    low = np.concatenate([bone.xzx_min for bone in skeleton])
    high = np.concatenate([bone.xzx_max for bone in skeleton])

    def f(A):
        x = transformed_tips(copy_skeleton_at(skeleton, A), b)
        return float(np.sum((x - targets) ** 2))

    def grad_f(A):
        posed = copy_skeleton_at(skeleton, A)
        x = transformed_tips(posed, b)
        J = kinematics_jacobian(posed, b)
        return 2.0 * (J.T @ (x - targets))

    def proj_z(A):
        np.clip(A, low, high, out=A)
        return A

    return f, grad_f, proj_z
