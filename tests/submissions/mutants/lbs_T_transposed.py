"""target: linear_blend_skinning. Multiplies row vectors by T instead of T transposed, V_h @ T[j], which applies T[j] transposed."""
import numpy as np


def linear_blend_skinning(V, skeleton, T, W):
    V = np.asarray(V, dtype=float)
    W = np.asarray(W, dtype=float)
    n = V.shape[0]
    V_h = np.hstack([V, np.ones((n, 1))])
    U = np.zeros((n, 3))
    for j, bone in enumerate(skeleton):
        column = bone.weight_index
        if column < 0:
            continue
        moved = V_h @ np.asarray(T[j], dtype=float)
        U = U + W[:, column:column + 1] * moved[:, :3]
    return U
