"""Small kinlib-side helpers the views use so they need no student function
except the one they are showing.

None of these is an assignment function, nor does any do one's job:
``set_angles`` poses bones *in place* (the views pose copies they keep for
themselves; ``copy_skeleton_at`` must return new bones and leave its input
alone), and the rigid fallback for skinning only moves each vertex with one
bone.
"""
from __future__ import annotations

import numpy as np


def stacked_angles(skeleton) -> np.ndarray:
    """The skeleton's own angles, stacked ``[θ11, θ12, θ13, θ21, ...]`` (3m,)."""
    return np.concatenate([bone.xzx for bone in skeleton]) if skeleton else np.zeros(0)


def set_angles(bones, A) -> None:
    """Give bone ``i`` of ``bones`` the angles ``A[3i:3i+3]`` (degrees), in place.

    The bones given are changed (and nothing is returned): a view poses the
    copies of a rig's bones it keeps for itself, so it can pose a rig before
    the assignment's ``copy_skeleton_at`` is written.

    Raises
    ------
    ValueError
        If ``A`` does not have ``3m`` entries (and then no bone is changed).
    """
    A = np.asarray(A, dtype=float).reshape(-1)
    if A.size != 3 * len(bones):
        raise ValueError(f"expected 3 angles per bone = {3 * len(bones)} angles, got {A.size}")
    for i, bone in enumerate(bones):
        bone.xzx = A[3 * i:3 * i + 3].copy()


def tips_from_transforms(skeleton, T, bones) -> np.ndarray:
    """Pose tips ``T_b @ rest_T_b @ [length_b, 0, 0, 1]`` of ``bones``, as (k, 3)."""
    return np.array([(T[b] @ skeleton[b].rest_T @ [skeleton[b].length, 0, 0, 1])[:3]
                     for b in bones]).reshape(-1, 3)


def strongest_bone(skeleton, W) -> np.ndarray:
    """For each vertex, the bone of its largest weight (``-1`` if none).

    Returns
    -------
    (n,) int ndarray
        Indices into ``skeleton``; ``-1`` where the largest weight's column
        belongs to no bone (or is zero).
    """
    if W is None:
        return np.zeros(0, dtype=int)
    W = np.asarray(W, dtype=float)
    bone_of_column = np.full(W.shape[1], -1)
    for j in reversed(range(len(skeleton))):  # the first bone of a column wins
        if 0 <= skeleton[j].weight_index < W.shape[1]:
            bone_of_column[skeleton[j].weight_index] = j
    result = bone_of_column[W.argmax(axis=1)]
    result[W.max(axis=1) <= 0] = -1
    return result


def rigid_skinning(V, T, vertex_bone) -> np.ndarray:
    """Move each vertex rigidly with one bone: ``T[vertex_bone[i]] @ [V[i], 1]``.

    Vertices whose bone is ``-1`` stay where they are. A crude stand-in for
    linear blend skinning (the joints crease), used until it is written.
    """
    V = np.asarray(V, dtype=float)
    transforms = np.concatenate([np.asarray(T, dtype=float), np.eye(4)[None]])  # -1 -> identity
    chosen = transforms[vertex_bone]                                        # (n, 4, 4)
    return np.einsum("nij,nj->ni", chosen[:, :3, :3], V) + chosen[:, :3, 3]

