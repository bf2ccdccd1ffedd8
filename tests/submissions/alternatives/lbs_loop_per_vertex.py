"""target: linear_blend_skinning. Two plain loops, vertex by vertex and bone by bone, one 4x4 product per pair."""
import numpy as np


def linear_blend_skinning(V, skeleton, T, W):
    V = np.asarray(V, dtype=float)
    W = np.asarray(W, dtype=float)
    U = np.zeros((len(V), 3))
    for i in range(len(V)):
        v = np.array([V[i, 0], V[i, 1], V[i, 2], 1.0])
        for j, bone in enumerate(skeleton):
            if bone.weight_index == -1:
                continue
            U[i] += W[i, bone.weight_index] * (np.asarray(T[j], dtype=float) @ v)[:3]
    return U
