"""target: forward_kinematics. One pass over the list, assuming every parent comes before its children: a parent listed later is still all zeros when its child reads it."""
import numpy as np


def forward_kinematics(skeleton):
    T = np.zeros((len(skeleton), 4, 4))
    for i, bone in enumerate(skeleton):
        parent_T = np.eye(4) if bone.parent_index == -1 else T[bone.parent_index]
        rest = bone.rest_T
        T[i] = parent_T @ rest @ euler_angles_to_transform(bone.xzx) @ np.linalg.inv(rest)
    return T
