"""target: copy_skeleton_at. copy.deepcopy of the whole skeleton, then each new bone's xzx set from a float copy of A."""
import copy

import numpy as np


def copy_skeleton_at(skeleton, A):
    angles = np.array(A, dtype=float).ravel()
    if angles.size != 3 * len(skeleton):
        raise ValueError(f"copy_skeleton_at: {angles.size} angles for {len(skeleton)} bones")
    new_skeleton = copy.deepcopy(skeleton)
    for i, bone in enumerate(new_skeleton):
        bone.xzx = angles[3 * i:3 * i + 3].copy()
    return new_skeleton
