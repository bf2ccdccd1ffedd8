"""target: copy_skeleton_at. Copies the bones with copy.copy (shallow), so rest_T and the limits arrays are shared with the input skeleton."""
import copy

import numpy as np


def copy_skeleton_at(skeleton, A):
    A = np.array(A, dtype=float).flatten()
    if len(A) != 3 * len(skeleton):
        raise ValueError(f"copy_skeleton_at: expected {3 * len(skeleton)} angles, got {len(A)}")
    new_skeleton = []
    for i, bone in enumerate(skeleton):
        new_bone = copy.copy(bone)
        new_bone.xzx = A[3 * i:3 * i + 3].copy()
        new_skeleton.append(new_bone)
    return new_skeleton
