"""Known mistakes, recomputed: feedback that says what a wrong answer looks like.

When a matrix or vector result is wrong, the numbers alone ("bone 6, row 0,
column 1: expected -0.985, got 0.674") do not teach. For the functions whose
mistakes are well known, each ``*_mistakes(case)`` below computes what the
common wrong versions would return on the case's own input, built from the
reference's building blocks, and ``close_to(..., mistakes=...)`` names the
one the student's answer equals. Only the description reaches the student,
never a reference value.
"""
from __future__ import annotations

import numpy as np

from autograder import reference
from kinlib.bone import topological_order


def _rx(degrees):
    return reference.euler_angles_to_transform([degrees, 0.0, 0.0])


def _rz(degrees):
    return reference.euler_angles_to_transform([0.0, degrees, 0.0])


def _ry(degrees):
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1]])


def _eulers(xzx):
    """The common wrong versions of R(xzx) = Rx(θ3) Rz(θ2) Rx(θ1)."""
    t1, t2, t3 = (float(a) for a in np.asarray(xzx, dtype=float).reshape(3))
    return {
        "the three turns in the opposite order, Rx(θ1) Rz(θ2) Rx(θ3)": _rx(t1) @ _rz(t2) @ _rx(t3),
        "the angles taken as radians, not degrees":
            reference.euler_angles_to_transform(np.degrees([t1, t2, t3])),
        "the bend about y instead of z": _rx(t3) @ _ry(t2) @ _rx(t1),
        "the axes z-x-z instead of x-z-x, Rz(θ3) Rx(θ2) Rz(θ1)": _rz(t3) @ _rx(t2) @ _rz(t1),
        "rotations turning the other way (sin with the wrong sign)": _rx(-t3) @ _rz(-t2) @ _rx(-t1),
        "the transpose (the inverse rotation)": (_rx(t3) @ _rz(t2) @ _rx(t1)).T,
    }


def euler_angles_to_transform_mistakes(case):
    return list(_eulers(case.args[0]).items())


def _forward(skeleton, local, parent_on_the_right=False):
    """FK with ``local(bone)`` in place of rest_T R rest_T^-1 (the parent's pose on
    the left as specified, or on the right)."""
    T = np.zeros((len(skeleton), 4, 4))
    for i in topological_order(skeleton):
        p = skeleton[i].parent_index
        above = np.eye(4) if p == -1 else T[p]
        T[i] = local(skeleton[i]) @ above if parent_on_the_right else above @ local(skeleton[i])
    return T


def forward_kinematics_mistakes(case):
    skeleton = case.args[0]
    inverse = np.linalg.inv
    E = reference.euler_angles_to_transform
    wrong = {
        "the parent's pose multiplied on the wrong side (T = local · T_parent)":
            _forward(skeleton, lambda b: b.rest_T @ E(b.xzx) @ inverse(b.rest_T), parent_on_the_right=True),
        "rest_T⁻¹ on the wrong side (T_parent · rest_T⁻¹ · R · rest_T)":
            _forward(skeleton, lambda b: inverse(b.rest_T) @ E(b.xzx) @ b.rest_T),
        "no rest_T⁻¹ (T_parent · rest_T · R)": _forward(skeleton, lambda b: b.rest_T @ E(b.xzx)),
        "the rotation applied without going to the canonical frame (T_parent · R)":
            _forward(skeleton, lambda b: E(b.xzx)),
        "a root's own angles left out":
            _forward(skeleton, lambda b: np.eye(4) if b.parent_index == -1
                     else b.rest_T @ E(b.xzx) @ inverse(b.rest_T)),
    }
    for description, rotation in _eulers([0, 0, 0]).items():   # the Euler mistakes, bone by bone
        wrong[f"every bone turned by {description}"] = _forward(
            skeleton, lambda b, d=description: b.rest_T @ _eulers(b.xzx)[d] @ inverse(b.rest_T))
    return list(wrong.items())


def transformed_tips_mistakes(case):
    skeleton, b = case.args
    T = reference.forward_kinematics(skeleton)
    b = np.asarray(b, dtype=int).reshape(-1)

    def stacked(point):
        return np.concatenate([(T[j] @ point(skeleton[j]))[:3] for j in b]) if len(b) else np.zeros(0)
    return [
        ("the tails of the bones, not their tips (no (ℓ, 0, 0, 1))",
         stacked(lambda bone: bone.rest_T @ [0.0, 0.0, 0.0, 1.0])),
        ("T · (ℓ, 0, 0, 1) without rest_T (the tip in the canonical frame)",
         stacked(lambda bone: np.array([bone.length, 0.0, 0.0, 1.0]))),
        ("the length added along the world's x axis at the rest tail, not along the bone",
         stacked(lambda bone: np.append(bone.rest_T[:3, 3] + [bone.length, 0.0, 0.0], 1.0))),
    ]


def linear_blend_skinning_mistakes(case):
    V, skeleton, T, W = case.args
    V, T, W = (np.asarray(a, dtype=float) for a in (V, T, W))
    homogeneous = np.hstack([V, np.ones((len(V), 1))])

    def blend(moved, column=lambda j, bone: bone.weight_index, renormalised=False):
        U, total = np.zeros_like(V), np.zeros((len(V), 1))
        for j, bone in enumerate(skeleton):
            c = column(j, bone)
            if 0 <= c < W.shape[1]:
                U += W[:, [c]] * moved(j)
                total += W[:, [c]]
        return U / np.where(total == 0, 1.0, total) if renormalised else U

    def rigid(j):
        return (homogeneous @ T[j].T)[:, :3]
    return [
        ("each T applied transposed (row vectors times T, V_h · T, not V_h · Tᵀ)",
         blend(lambda j: (homogeneous @ T[j])[:, :3])),
        ("the bone's position in the list used as its column of W, not its weight_index",
         blend(rigid, column=lambda j, bone: j)),
        ("the weights renormalised per vertex (divided by the sum of the weights used)",
         blend(rigid, renormalised=True)),
        ("the translation of T left out (the vertices moved as directions, w = 0)",
         blend(lambda j: V @ T[j, :3, :3].T)),
    ]


def kinematics_jacobian_mistakes(case):
    J = reference.kinematics_jacobian(*case.args)
    return [
        ("derivatives per radian, not per degree (180/π ≈ 57.3 times too large)", J * 180 / np.pi),
        ("twice the derivative (a central difference divided by h instead of 2h)", 2 * J),
        ("the derivative with the wrong sign (x(θ) − x(θ + h), or the step subtracted)", -J),
    ]

