"""``kinematics_jacobian`` as the grader serves it: the reference's numbers, bit for bit, faster.

``kinematics_jacobian(skeleton, b)`` computes every bone's transform once and,
for each column, only the perturbed bone's subtree again, with the reference's
own operations in its order, so every entry is the reference's
(``tests/grader/test_served_jacobian.py`` compares them bit for bit). A
skeleton whose parent indices are not all -1 or a bone's index goes to the
reference itself.

Used only in the grader's process: where it serves ``kinematics_jacobian`` to a
submission (``served_while_grading``), and inside the ``grad_f`` it hands to a
submission's gradient descent (``end_effectors_objective_and_gradient``).

Design notes: docs/internals.md, section autograder/reference/_served_jacobian.py.
"""
import numpy as np

from kinlib.assignment.kinematics_jacobian import H

from .copy_skeleton_at import copy_skeleton_at
from .end_effectors_objective_and_gradient import (
    end_effectors_objective_and_gradient as reference_objective_and_gradient)
from .euler_angles_to_transform import euler_angles_to_transform
from .forward_kinematics import forward_kinematics, rigid_inverse
from .kinematics_jacobian import kinematics_jacobian as reference_kinematics_jacobian
from .transformed_tips import transformed_tips


def _tips(T, skeleton, b):
    """``transformed_tips`` of the skeleton whose transforms are ``T`` (the same expression)."""
    tips = [(T[i] @ skeleton[i].rest_T @ [skeleton[i].length, 0, 0, 1])[:3]
            for i in np.asarray(b, dtype=int).reshape(-1)]
    return np.concatenate(tips) if tips else np.zeros(0)


def _subtrees(skeleton) -> list[list[int]]:
    """``_subtrees(skeleton)[k]``: bone k and the bones below it, parents before children."""
    children = [[] for _ in skeleton]
    for i, bone in enumerate(skeleton):
        if bone.parent_index != -1:
            children[bone.parent_index].append(i)
    subtrees = []
    for k in range(len(skeleton)):
        order = [k]
        for i in order:   # the list grows while we walk it: breadth first
            order.extend(children[i])
        subtrees.append(order)
    return subtrees


def kinematics_jacobian(skeleton, b):
    """The reference ``kinematics_jacobian(skeleton, b)``, bit for bit."""
    m = len(skeleton)
    if any(not -1 <= bone.parent_index < m for bone in skeleton):
        return reference_kinematics_jacobian(skeleton, b)
    a = np.concatenate([bone.xzx for bone in skeleton])
    T = forward_kinematics(skeleton)   # raises for a cycle, as the reference's first call does
    x = _tips(T, skeleton, b)
    J = np.zeros((x.size, a.size))
    rotations = [euler_angles_to_transform(bone.xzx) for bone in skeleton]
    inverses = [rigid_inverse(bone.rest_T) for bone in skeleton]
    subtrees = _subtrees(skeleton)
    for j in range(a.size):
        a_plus_h = a.copy()
        a_plus_h[j] += H
        k = j // 3
        posed = T.copy()
        for i in subtrees[k]:
            bone = skeleton[i]
            rotation = euler_angles_to_transform(a_plus_h[3 * k:3 * k + 3].copy()) if i == k else rotations[i]
            parent_T = np.eye(4) if bone.parent_index == -1 else posed[bone.parent_index]
            posed[i] = parent_T @ bone.rest_T @ rotation @ inverses[i]
        J[:, j] = (_tips(posed, skeleton, b) - x) / H
    return J


def end_effectors_objective_and_gradient(skeleton, b, xb0):
    """The reference's ``(f, grad_f, proj_z)``, with ``grad_f`` on this Jacobian: the same bits.

    The energies the grader hands to a submission's gradient descent
    (``cases/projected_gradient_descent.py``) are the reference's; only the
    Jacobian inside ``grad_f`` is computed the faster way above, so every
    gradient is the reference's bit for bit (``test_served_jacobian.py``).
    """
    f, _, proj_z = reference_objective_and_gradient(skeleton, b, xb0)
    skeleton = [bone.copy() for bone in skeleton]   # as the reference keeps its own copy
    b = np.asarray(b, dtype=int).reshape(-1)
    xb0 = np.asarray(xb0, dtype=float).reshape(-1).copy()

    def grad_f(A):
        posed = copy_skeleton_at(skeleton, A)
        J = kinematics_jacobian(posed, b)
        return 2 * J.T @ (transformed_tips(posed, b) - xb0)

    return f, grad_f, proj_z
