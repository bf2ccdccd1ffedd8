"""target: linear_blend_skinning. Divides each vertex's result by the sum of its weights, i.e. renormalises W per row."""
import numpy as np


def linear_blend_skinning(V, skeleton, T, W):
    V = np.asarray(V, dtype=float)
    W = np.asarray(W, dtype=float)
    n = V.shape[0]
    V_h = np.hstack([V, np.ones((n, 1))])
    U = np.zeros((n, 3))
    total = np.zeros((n, 1))
    for j, bone in enumerate(skeleton):
        column = bone.weight_index
        if column < 0:
            continue
        moved = (np.asarray(T[j], dtype=float) @ V_h.T).T
        U = U + W[:, column:column + 1] * moved[:, :3]
        total = total + W[:, column:column + 1]
    return U / np.where(total == 0, 1.0, total)
