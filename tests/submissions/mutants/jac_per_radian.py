"""target: kinematics_jacobian. Divides the difference by the step in radians (np.radians(h)), giving length per radian instead of per degree (180/pi too large)."""
import numpy as np


def kinematics_jacobian(skeleton, b):
    h = 1e-7
    angles = np.concatenate([bone.xzx for bone in skeleton])
    x0 = transformed_tips(skeleton, b)
    J = np.zeros((len(x0), len(angles)))
    for j in range(len(angles)):
        bumped = angles.copy()
        bumped[j] += h
        J[:, j] = (transformed_tips(copy_skeleton_at(skeleton, bumped), b) - x0) / np.radians(h)
    return J
