"""target: forward_kinematics. Recursive: each bone's transform is its parent's (computed on demand and memoised in a dict) times its local transform."""
import numpy as np


def forward_kinematics(skeleton):
    memo = {}

    def pose_of(i):
        if i not in memo:
            bone = skeleton[i]
            parent = np.eye(4) if bone.parent_index == -1 else pose_of(bone.parent_index)
            local = bone.rest_T @ euler_angles_to_transform(bone.xzx) @ np.linalg.inv(bone.rest_T)
            memo[i] = parent @ local
        return memo[i]

    T = np.zeros((len(skeleton), 4, 4))
    for i in range(len(skeleton)):
        T[i] = pose_of(i)
    return T
