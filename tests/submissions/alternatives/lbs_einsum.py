"""target: linear_blend_skinning. Vectorised with einsum over the weighted bones only (T of the others is never touched)."""
import numpy as np


def linear_blend_skinning(V, skeleton, T, W):
    V = np.asarray(V, dtype=float)
    W = np.asarray(W, dtype=float)
    T = np.asarray(T, dtype=float)
    bones = [j for j, bone in enumerate(skeleton) if bone.weight_index >= 0]
    columns = [skeleton[j].weight_index for j in bones]
    V_h = np.concatenate([V, np.ones((len(V), 1))], axis=1)          # (n, 4)
    moved = np.einsum("bij,nj->nbi", T[bones][:, :3, :], V_h)        # (n, q, 3)
    return np.einsum("nb,nbi->ni", W[:, columns], moved)
