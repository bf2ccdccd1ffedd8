import numpy as np

from kinlib.assignment import kinematics_jacobian as _stub
from kinlib.assignment.kinematics_jacobian import H

from ._spec import specified_by
from .copy_skeleton_at import copy_skeleton_at
from .transformed_tips import transformed_tips


@specified_by(_stub)
def kinematics_jacobian(skeleton, b):
    a = np.concatenate([bone.xzx for bone in skeleton])
    x = transformed_tips(skeleton, b)
    J = np.zeros((x.size, a.size))
    for j in range(a.size):
        a_plus_h = a.copy()
        a_plus_h[j] += H
        J[:, j] = (transformed_tips(copy_skeleton_at(skeleton, a_plus_h), b) - x) / H
    return J
