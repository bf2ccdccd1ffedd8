"""The kinematic Jacobian J = dx/dA four ways: finite differences (the
assignment's), analytic, forward-mode and reverse-mode differentiation.

Units are length per degree, as in the assignment; J has shape (3k, 3m) for
k effectors and m bones. All four agree to rounding (1e-9 and better, tested)
except finite differences (error about 2e-9·|x|, tested within 1e-6·|x|).
The analytic one is ``autograder.reference.analytic_jacobian`` (the grader
uses it too, and never imports the lab); forward mode pushes tangents down
the tree (O(m²)); reverse mode is CasADi's ``jtimes`` on the symbolic tips
(``autograder.lab.symbolic_fk``).
Design notes (the derivations): docs/internals.md, section autograder/lab/jacobians.py.
"""
from __future__ import annotations

import numpy as np

from kinlib import topological_order

from .. import reference
from ..reference.analytic_jacobian import analytic_jacobian, rotation_derivatives  # noqa: F401 (the 4 ways)


def forward_mode_jacobian(skeleton, b) -> np.ndarray:
    """(3k, 3m) Jacobian by forward-mode differentiation (tangents down the tree)."""
    b = np.asarray(b, dtype=int).reshape(-1)
    m = len(skeleton)
    T = np.zeros((m, 4, 4))
    dT = np.zeros((m, 3 * m, 4, 4))          # dT[i, a] = ∂T_i/∂A_a
    for i in topological_order(skeleton):
        bone = skeleton[i]
        inverse = np.linalg.inv(bone.rest_T)
        M = bone.rest_T @ reference.euler_angles_to_transform(bone.xzx) @ inverse
        dM = bone.rest_T @ rotation_derivatives(bone.xzx) @ inverse   # (3, 4, 4)
        if bone.parent_index == -1:
            T[i], dT[i] = M, 0.0
        else:
            p = bone.parent_index
            T[i] = T[p] @ M
            dT[i] = dT[p] @ M
        parent = np.eye(4) if bone.parent_index == -1 else T[bone.parent_index]
        dT[i, 3 * i:3 * i + 3] += parent @ dM
    rows = []
    for effector in b:
        y = skeleton[effector].rest_T @ [skeleton[effector].length, 0, 0, 1]
        rows.append((dT[effector] @ y)[:, :3].T)   # (3, 3m)
    return np.vstack(rows) if rows else np.zeros((0, 3 * m))


def reverse_mode_jacobian(skeleton, b) -> np.ndarray:
    """(3k, 3m) Jacobian by CasADi's reverse mode (one adjoint sweep per row)."""
    import casadi as ca

    from .symbolic_fk import symbolic_tips

    A, x = symbolic_tips(skeleton, b)
    rows = x.shape[0]
    transposed = ca.jtimes(x, A, ca.SX.eye(rows), True)     # Jᵀ, (3m, 3k)
    function = ca.Function("jacobian_transposed", [A], [transposed])
    a = np.concatenate([bone.xzx for bone in skeleton])
    return np.array(function(a)).T
