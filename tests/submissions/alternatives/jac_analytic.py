"""target: kinematics_jacobian. Analytic, no finite differences: for each ancestor i of an effector, d tip / d theta = T_parent @ rest_T_i @ dE_i @ inv(rest_T_i) @ inv(T_i) @ tip, with dE the derivative of one twist-bend-twist factor (times pi/180 per degree)."""
import math

import numpy as np


def kinematics_jacobian(skeleton, b):
    b = np.asarray(b, dtype=int).reshape(-1)
    m = len(skeleton)
    T = forward_kinematics(skeleton)
    per_degree = math.pi / 180

    def rx(a, derivative=False):
        c, s = math.cos(a), math.sin(a)
        if derivative:
            return np.array([[0, 0, 0], [0, -s, -c], [0, c, -s]])
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])

    def rz(a, derivative=False):
        c, s = math.cos(a), math.sin(a)
        if derivative:
            return np.array([[-s, -c, 0], [c, -s, 0], [0, 0, 0]])
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])

    def euler_derivatives(xzx):
        t1, t2, t3 = np.radians(np.asarray(xzx, dtype=float))
        factors = (rx(t3) @ rz(t2) @ rx(t1, True),
                   rx(t3) @ rz(t2, True) @ rx(t1),
                   rx(t3, True) @ rz(t2) @ rx(t1))
        out = []
        for R in factors:
            dE = np.zeros((4, 4))
            dE[:3, :3] = R * per_degree
            out.append(dE)
        return out

    J = np.zeros((3 * len(b), 3 * m))
    for k, e in enumerate(b):
        effector = skeleton[e]
        tip = T[e] @ effector.rest_T @ np.array([effector.length, 0.0, 0.0, 1.0])
        i = e
        while i != -1:
            bone = skeleton[i]
            parent_T = np.eye(4) if bone.parent_index == -1 else T[bone.parent_index]
            below = np.linalg.inv(bone.rest_T) @ np.linalg.inv(T[i]) @ tip
            for c, dE in enumerate(euler_derivatives(bone.xzx)):
                J[3 * k:3 * k + 3, 3 * i + c] = (parent_T @ bone.rest_T @ dE @ below)[:3]
            i = bone.parent_index
    return J
