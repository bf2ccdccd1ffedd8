"""target: transformed_tips. Ignores the length: transforms the tail, T_b @ rest_T_b @ [0, 0, 0, 1]."""
import numpy as np


def transformed_tips(skeleton, b):
    T = forward_kinematics(skeleton)
    indices = np.asarray(b, dtype=int).reshape(-1)
    out = np.zeros(3 * len(indices))
    for k in range(len(indices)):
        bone = skeleton[indices[k]]
        moved = T[indices[k]] @ bone.rest_T @ np.array([0.0, 0.0, 0.0, 1.0])
        out[3 * k:3 * k + 3] = moved[:3]
    return out
