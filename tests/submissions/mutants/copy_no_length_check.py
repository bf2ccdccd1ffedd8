"""target: copy_skeleton_at. Never checks len(A) == 3m: extra angles are silently ignored instead of raising ValueError."""
import numpy as np

from kinlib import Bone


def copy_skeleton_at(skeleton, A):
    A = np.array(A, dtype=float).flatten()
    new_skeleton = []
    for i, bone in enumerate(skeleton):
        new_skeleton.append(Bone(bone.parent_index, bone.weight_index, bone.rest_T.copy(),
                                 bone.length, A[3 * i:3 * i + 3].copy(),
                                 bone.xzx_min.copy(), bone.xzx_max.copy()))
    return new_skeleton
