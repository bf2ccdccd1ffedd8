import numpy as np

from kinlib.assignment import copy_skeleton_at as _stub

from ._spec import specified_by


@specified_by(_stub)
def copy_skeleton_at(skeleton, A):
    A = np.asarray(A, dtype=float).reshape(-1)
    if A.size != 3 * len(skeleton):
        raise ValueError(f"copy_skeleton_at: A has {A.size} entries, expected "
                         f"3 per bone = {3 * len(skeleton)}")
    copy = [bone.copy() for bone in skeleton]
    for i, bone in enumerate(copy):
        bone.xzx = A[3 * i:3 * i + 3].copy()
    return copy
