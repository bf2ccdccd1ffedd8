"""target: kinematics_jacobian. Central differences (x(a + h e_j) - x(a - h e_j)) divided by h instead of 2h, so J comes out doubled."""
import numpy as np


def kinematics_jacobian(skeleton, b):
    h = 1e-7
    angles = np.concatenate([bone.xzx for bone in skeleton])
    x0 = transformed_tips(skeleton, b)
    J = np.zeros((len(x0), len(angles)))
    for j in range(len(angles)):
        plus, minus = angles.copy(), angles.copy()
        plus[j] += h
        minus[j] -= h
        J[:, j] = (transformed_tips(copy_skeleton_at(skeleton, plus), b)
                   - transformed_tips(copy_skeleton_at(skeleton, minus), b)) / h
    return J
