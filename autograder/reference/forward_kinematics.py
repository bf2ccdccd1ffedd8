import numpy as np

from kinlib.assignment import forward_kinematics as _stub

from ._spec import specified_by
from .euler_angles_to_transform import euler_angles_to_transform


def rigid_inverse(T):
    """Inverse of a rigid 4x4 transform: [Rᵀ, -Rᵀ t]."""
    inverse = np.eye(4)
    inverse[:3, :3] = T[:3, :3].T
    inverse[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return inverse


@specified_by(_stub)
def forward_kinematics(skeleton):
    m = len(skeleton)
    T = np.zeros((m, 4, 4))
    known = [False] * m
    for i in range(m):
        # Walk up from bone i until a root or a bone whose pose is known,
        # remembering the way on a stack ...
        stack = []
        j = i
        while j != -1 and not known[j]:
            stack.append(j)
            j = skeleton[j].parent_index
            if len(stack) > m:
                raise ValueError(f"bone {i} has a cycle among its ancestors")
        # ... then come back down it, parents before children.
        while stack:
            j = stack.pop()
            bone = skeleton[j]
            parent_T = np.eye(4) if bone.parent_index == -1 else T[bone.parent_index]
            T[j] = (parent_T @ bone.rest_T @ euler_angles_to_transform(bone.xzx)
                    @ rigid_inverse(bone.rest_T))
            known[j] = True
    return T
