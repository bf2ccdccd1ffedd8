"""target: transformed_tips. Forgets rest_T: T_b @ [length_b, 0, 0, 1], the tip of the canonical bone."""
import numpy as np


def transformed_tips(skeleton, b):
    T = forward_kinematics(skeleton)
    indices = np.asarray(b, dtype=int).reshape(-1)
    out = np.zeros(3 * len(indices))
    for k in range(len(indices)):
        bone = skeleton[indices[k]]
        moved = T[indices[k]] @ np.array([bone.length, 0.0, 0.0, 1.0])
        out[3 * k:3 * k + 3] = moved[:3]
    return out
