"""target: transformed_tips. Returns the tips as a (k, 3) array, one row per bone, instead of the flat (3k,) vector."""
import numpy as np


def transformed_tips(skeleton, b):
    T = forward_kinematics(skeleton)
    tips = []
    for i in np.asarray(b, dtype=int).reshape(-1):
        bone = skeleton[i]
        tips.append((T[i] @ bone.rest_T @ np.array([bone.length, 0.0, 0.0, 1.0]))[:3])
    return np.array(tips).reshape(-1, 3)
