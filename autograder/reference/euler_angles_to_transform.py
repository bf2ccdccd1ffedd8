import numpy as np

from kinlib.assignment import euler_angles_to_transform as _stub

from ._spec import specified_by


def _rotation_x(degrees):
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _rotation_z(degrees):
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


@specified_by(_stub)
def euler_angles_to_transform(xzx):
    twist1, bend, twist2 = np.asarray(xzx, dtype=float).reshape(3)
    T = np.eye(4)
    T[:3, :3] = _rotation_x(twist2) @ _rotation_z(bend) @ _rotation_x(twist1)
    return T
