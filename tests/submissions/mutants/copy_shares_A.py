"""target: copy_skeleton_at. Gives each copied bone a view A[3i:3i+3] of the caller's A as its xzx (no .copy()), so the copy and A share memory."""
import numpy as np


def copy_skeleton_at(skeleton, A):
    A = np.asarray(A, dtype=float).reshape(-1)
    if len(A) != 3 * len(skeleton):
        raise ValueError(f"copy_skeleton_at: expected {3 * len(skeleton)} angles, got {len(A)}")
    new_skeleton = []
    for i, bone in enumerate(skeleton):
        new_bone = bone.copy()
        new_bone.xzx = A[3 * i:3 * i + 3]
        new_skeleton.append(new_bone)
    return new_skeleton
