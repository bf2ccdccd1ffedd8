"""target: copy_skeleton_at. Poses the input bones (bone.xzx = ...) and then returns copies of them, so the caller's skeleton is changed."""
import numpy as np


def copy_skeleton_at(skeleton, A):
    A = np.array(A, dtype=float).flatten()
    if len(A) != 3 * len(skeleton):
        raise ValueError(f"copy_skeleton_at: expected {3 * len(skeleton)} angles, got {len(A)}")
    for i, bone in enumerate(skeleton):
        bone.xzx = A[3 * i:3 * i + 3].copy()
    return [bone.copy() for bone in skeleton]
