import numpy as np

from kinlib.assignment import end_effectors_objective_and_gradient as _stub

from ._spec import specified_by
from .copy_skeleton_at import copy_skeleton_at
from .kinematics_jacobian import kinematics_jacobian
from .transformed_tips import transformed_tips


@specified_by(_stub)
def end_effectors_objective_and_gradient(skeleton, b, xb0):
    skeleton = [bone.copy() for bone in skeleton]  # later edits by the caller don't leak in
    b = np.asarray(b, dtype=int).reshape(-1)
    xb0 = np.asarray(xb0, dtype=float).reshape(-1).copy()
    if xb0.size != 3 * b.size:
        raise ValueError(f"end_effectors_objective_and_gradient: xb0 has {xb0.size} "
                         f"entries, expected 3 per effector = {3 * b.size}")
    lower = np.concatenate([bone.xzx_min for bone in skeleton])
    upper = np.concatenate([bone.xzx_max for bone in skeleton])

    def f(A):
        residual = transformed_tips(copy_skeleton_at(skeleton, A), b) - xb0
        return float(residual @ residual)

    def grad_f(A):
        posed = copy_skeleton_at(skeleton, A)
        J = kinematics_jacobian(posed, b)
        return 2 * J.T @ (transformed_tips(posed, b) - xb0)

    def proj_z(A):
        return np.clip(np.asarray(A, dtype=float), lower, upper)

    return f, grad_f, proj_z
