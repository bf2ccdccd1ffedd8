"""target: forward_kinematics. Builds children lists, then walks the forest from the roots with an explicit stack (depth first), so every parent is done before its children; rest_T inverted as [R^T, -R^T t]."""
import numpy as np


def forward_kinematics(skeleton):
    m = len(skeleton)
    kids = [[] for _ in range(m)]
    roots = []
    for i, bone in enumerate(skeleton):
        if bone.parent_index == -1:
            roots.append(i)
        else:
            kids[bone.parent_index].append(i)
    T = np.zeros((m, 4, 4))
    stack = [(i, np.eye(4)) for i in roots]
    while stack:
        i, parent_T = stack.pop()
        rest = skeleton[i].rest_T
        rest_inv = np.eye(4)
        rest_inv[:3, :3] = rest[:3, :3].T
        rest_inv[:3, 3] = -rest[:3, :3].T @ rest[:3, 3]
        T[i] = parent_T @ rest @ euler_angles_to_transform(skeleton[i].xzx) @ rest_inv
        stack.extend((child, T[i]) for child in kids[i])
    return T
