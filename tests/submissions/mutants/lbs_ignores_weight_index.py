"""target: linear_blend_skinning. Uses the bone's position j in the list as its column of W instead of weight_index (and skips nobody)."""
import numpy as np


def linear_blend_skinning(V, skeleton, T, W):
    V = np.asarray(V, dtype=float)
    W = np.asarray(W, dtype=float)
    n = V.shape[0]
    V_h = np.hstack([V, np.ones((n, 1))])
    U = np.zeros((n, 3))
    for j in range(len(skeleton)):
        moved = (np.asarray(T[j], dtype=float) @ V_h.T).T
        U = U + W[:, j:j + 1] * moved[:, :3]
    return U
