"""target: linear_blend_skinning. Does not skip bones with weight_index -1, so W[:, -1] (the last column) weighs their (possibly NaN) transforms."""
import numpy as np


def linear_blend_skinning(V, skeleton, T, W):
    V = np.asarray(V, dtype=float)
    W = np.asarray(W, dtype=float)
    n = V.shape[0]
    V_h = np.hstack([V, np.ones((n, 1))])
    U = np.zeros((n, 3))
    for j, bone in enumerate(skeleton):
        column = bone.weight_index
        moved = (np.asarray(T[j], dtype=float) @ V_h.T).T
        U = U + W[:, [column]] * moved[:, :3]
    return U
