"""target: transformed_tips. Puts the rest tip at rest tail + (length, 0, 0) in world coordinates instead of along the bone (rest_T @ [length, 0, 0, 1])."""
import numpy as np


def transformed_tips(skeleton, b):
    T = forward_kinematics(skeleton)
    indices = np.asarray(b, dtype=int).reshape(-1)
    out = np.zeros(3 * len(indices))
    for k in range(len(indices)):
        bone = skeleton[indices[k]]
        tail = bone.rest_T[:3, 3]
        tip = np.append(tail + np.array([bone.length, 0.0, 0.0]), 1.0)
        moved = T[indices[k]] @ tip
        out[3 * k:3 * k + 3] = moved[:3]
    return out
