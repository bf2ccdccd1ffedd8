import numpy as np

from kinlib.assignment import transformed_tips as _stub

from ._spec import specified_by
from .forward_kinematics import forward_kinematics


@specified_by(_stub)
def transformed_tips(skeleton, b):
    T = forward_kinematics(skeleton)
    tips = [(T[i] @ skeleton[i].rest_T @ [skeleton[i].length, 0, 0, 1])[:3]
            for i in np.asarray(b, dtype=int).reshape(-1)]
    return np.concatenate(tips) if tips else np.zeros(0)
