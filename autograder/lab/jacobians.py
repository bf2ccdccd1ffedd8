"""The kinematic Jacobian J = dx/dA four ways: finite differences (the
assignment's), analytic, forward-mode and reverse-mode differentiation.

Units are length per degree, as in the assignment. All four agree to
rounding (1e-9 and better, tested) except finite differences, whose error is
about eps·|x|/h ≈ 2e-9·|x| (tested within 1e-6·|x|).

Analytic
--------
Let bone j sit above effector b (j = b included). Write its pose as
``T_j = P_j · R_j(θ) · Q_j`` with ``P_j = T_parent(j) · rest_T_j`` and
``Q_j = rest_T_j⁻¹``. Everything below j moves with it:
``T_b = T_j · (T_j⁻¹ T_b)``, so an angle θ_jk of bone j changes the tip
``x_b = T_b · y_b`` (``y_b = rest_T_b · (ℓ_b, 0, 0, 1)``) by

    ∂x_b/∂θ_jk = P_j · ∂R_j/∂θ_jk · Q_j · T_j⁻¹ · x_b.

With ``R = Rx(θ3) Rz(θ2) Rx(θ1)`` and ``dRw(φ)/dφ = c · Rw(φ) · Kw`` (``Kw``
the cross-product matrix of axis w, ``c = π/180`` per degree):

    ∂R/∂θ1 = c · Rx(θ3) Rz(θ2) Rx(θ1) Kx
    ∂R/∂θ2 = c · Rx(θ3) Rz(θ2) Kz Rx(θ1)
    ∂R/∂θ3 = c · Kx Rx(θ3) Rz(θ2) Rx(θ1)

One pass over the bones gives every T; each column then costs a few 4x4
products per effector: O(m · k) work for m bones and k effectors.

The code is ``autograder.reference.analytic_jacobian`` (the grader's
gauss_newton_step cases use it too, and the grader never imports the lab).

Forward mode
------------
Our own: push tangents ``dT_i/dA`` (3m of them at once) down the tree with
the product rule, ``dT_i = dT_parent · M_i + T_parent · dM_i`` where
``M_i = rest_T_i R_i rest_T_i⁻¹`` and ``dM_i`` is non-zero only for bone i's
own three angles. O(m²): each bone carries 3m tangents.

Reverse mode
------------
CasADi's: the tips are built symbolically (``autograder.lab.symbolic_fk``) and
``jtimes(x, A, V, True)`` computes ``Jᵀ V`` by reverse sweeps, one per row
of J; we chose CasADi here because a hand-written tape would add nothing
to what the forward-mode code already teaches, and CasADi's reverse mode is
the one IPOPT uses.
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
