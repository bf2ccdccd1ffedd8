"""target: euler_angles_to_transform. Each factor from Rodrigues' formula R = I + sin(a) K + (1 - cos(a)) K^2 about the unit axis (K its cross-product matrix)."""
import numpy as np


def euler_angles_to_transform(xzx):
    t1, t2, t3 = np.deg2rad(np.asarray(xzx, dtype=float).reshape(3))

    def about(axis, a):
        x, y, z = axis
        K = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
        return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * (K @ K)

    X, Z = (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)
    E = np.eye(4)
    E[:3, :3] = about(X, t3) @ about(Z, t2) @ about(X, t1)
    return E
