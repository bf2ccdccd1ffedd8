"""target: euler_angles_to_transform. Multiplies the factors in reading order, R = Rx(θ1) @ Rz(θ2) @ Rx(θ3), so θ3 is applied first instead of θ1."""
import math

import numpy as np


def euler_angles_to_transform(xzx):
    t1, t2, t3 = [math.radians(float(a)) for a in np.asarray(xzx, dtype=float).reshape(3)]

    def rot_x(a):
        return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])

    def rot_z(a):
        return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])

    result = np.eye(4)
    result[:3, :3] = rot_x(t1) @ rot_z(t2) @ rot_x(t3)
    return result
