"""target: kinematics_jacobian. Makes the perturbed copy of the angles once, before the loop, so column j is taken at a + h (e_0 + ... + e_j)."""
import numpy as np


def kinematics_jacobian(skeleton, b):
    h = 1e-7
    angles = np.concatenate([bone.xzx for bone in skeleton])
    x0 = transformed_tips(skeleton, b)
    J = np.zeros((len(x0), len(angles)))
    bumped = angles.copy()
    for j in range(len(angles)):
        bumped[j] += h
        J[:, j] = (transformed_tips(copy_skeleton_at(skeleton, bumped), b) - x0) / h
    return J
