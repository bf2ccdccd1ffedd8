"""target: euler_angles_to_transform. Passes the angles to cos/sin as they are, i.e. treats the degrees as radians."""
import math

import numpy as np


def euler_angles_to_transform(xzx):
    t1, t2, t3 = [float(a) for a in np.asarray(xzx, dtype=float).reshape(3)]

    def rot_x(a):
        return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])

    def rot_z(a):
        return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])

    result = np.eye(4)
    result[:3, :3] = rot_x(t3) @ rot_z(t2) @ rot_x(t1)
    return result
