"""target: forward_kinematics. Composes in the wrong order, T_i = (rest_T_i @ E(xzx_i) @ inv(rest_T_i)) @ T_p (the parent's motion applied first)."""
import numpy as np


def forward_kinematics(skeleton):
    m = len(skeleton)
    T = np.zeros((m, 4, 4))
    done = [False] * m
    remaining = m
    while remaining > 0:
        progress = False
        for i in range(m):
            if done[i]:
                continue
            bone = skeleton[i]
            p = bone.parent_index
            if p == -1:
                parent_T = np.eye(4)
            elif done[p]:
                parent_T = T[p]
            else:
                continue
            rest = bone.rest_T
            T[i] = rest @ euler_angles_to_transform(bone.xzx) @ np.linalg.inv(rest) @ parent_T
            done[i] = True
            remaining -= 1
            progress = True
        if not progress:
            raise ValueError("forward_kinematics: the parents form a cycle")
    return T
