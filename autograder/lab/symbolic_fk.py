"""The forward kinematics in CasADi symbols: the tips as expressions of the angles.

The same FK as ``autograder.reference.forward_kinematics`` (conventions in
kinlib/conventions.py), built once per skeleton as a CasADi SX graph, so
CasADi can differentiate it (``jacobians.reverse_mode_jacobian``), compile it
(``compiled_ik``) and hand it to IPOPT (``exact_ik``). Depends on kinlib and
casadi only.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from kinlib import topological_order


def _rotation_x(degrees):
    c, s = ca.cos(degrees * np.pi / 180), ca.sin(degrees * np.pi / 180)
    return ca.vertcat(ca.horzcat(1, 0, 0, 0), ca.horzcat(0, c, -s, 0),
                      ca.horzcat(0, s, c, 0), ca.horzcat(0, 0, 0, 1))


def _rotation_z(degrees):
    c, s = ca.cos(degrees * np.pi / 180), ca.sin(degrees * np.pi / 180)
    return ca.vertcat(ca.horzcat(c, -s, 0, 0), ca.horzcat(s, c, 0, 0),
                      ca.horzcat(0, 0, 1, 0), ca.horzcat(0, 0, 0, 1))


def symbolic_tips(skeleton, b):
    """``(A, x)``: the angle symbols (3m,) and the effector tips x(A) (3k,)."""
    m = len(skeleton)
    A = ca.SX.sym("A", 3 * m)
    T = [None] * m
    for i in topological_order(skeleton):
        bone = skeleton[i]
        rest = ca.DM(bone.rest_T)
        rest_inverse = ca.DM(np.linalg.inv(bone.rest_T))
        R = _rotation_x(A[3 * i + 2]) @ _rotation_z(A[3 * i + 1]) @ _rotation_x(A[3 * i])
        parent = ca.DM.eye(4) if bone.parent_index == -1 else T[bone.parent_index]
        T[i] = parent @ rest @ R @ rest_inverse
    tips = [(T[j] @ ca.DM(skeleton[j].rest_T) @ ca.DM([skeleton[j].length, 0, 0, 1]))[:3]
            for j in np.asarray(b, dtype=int)]
    return A, ca.vertcat(*tips)
