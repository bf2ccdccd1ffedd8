"""target: linear_blend_skinning. Tests `if bone.weight_index:` for "has weights", which also skips the bone whose column is 0."""
import numpy as np


def linear_blend_skinning(V, skeleton, T, W):
    V = np.asarray(V, dtype=float)
    W = np.asarray(W, dtype=float)
    n = V.shape[0]
    V_h = np.hstack([V, np.ones((n, 1))])
    U = np.zeros((n, 3))
    for j, bone in enumerate(skeleton):
        if bone.weight_index:
            column = bone.weight_index
            moved = (np.asarray(T[j], dtype=float) @ V_h.T).T
            U = U + W[:, column:column + 1] * moved[:, :3]
    return U
