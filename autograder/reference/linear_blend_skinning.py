import numpy as np

from kinlib.assignment import linear_blend_skinning as _stub

from ._spec import specified_by


@specified_by(_stub)
def linear_blend_skinning(V, skeleton, T, W):
    V = np.asarray(V, dtype=float)
    W = np.asarray(W, dtype=float)
    T = np.asarray(T, dtype=float)
    U = np.zeros_like(V)
    for j, bone in enumerate(skeleton):
        if bone.weight_index >= 0:
            rigidly_moved = V @ T[j, :3, :3].T + T[j, :3, 3]
            U += W[:, [bone.weight_index]] * rigidly_moved
    return U
