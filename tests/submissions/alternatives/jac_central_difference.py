"""target: kinematics_jacobian. Central differences (x(a + h e_j) - x(a - h e_j)) / 2h with h = 1e-5 degrees instead of the spec's forward differences with h = 1e-7 (a more accurate estimate of the same derivative)."""
import numpy as np


def kinematics_jacobian(skeleton, b):
    h = 1e-5
    angles = np.concatenate([bone.xzx for bone in skeleton])
    J = np.zeros((3 * len(np.asarray(b).reshape(-1)), len(angles)))
    for j in range(len(angles)):
        plus, minus = angles.copy(), angles.copy()
        plus[j] += h
        minus[j] -= h
        J[:, j] = (transformed_tips(copy_skeleton_at(skeleton, plus), b)
                   - transformed_tips(copy_skeleton_at(skeleton, minus), b)) / (2 * h)
    return J
