"""Cases for kinematics_jacobian: trees, chains, shuffled order, several effectors.

Branches of the spec (kinlib/assignment/kinematics_jacobian.py), the wrong neighbour most
likely next to each, and the case that separates them:

| branch | plausible wrong neighbour | separated by |
|---|---|---|
| forward differences, h = 1e-7 degrees | per radian (57× too big), central difference divided by h | every case |
| each column perturbs one angle | the perturbation not reset between columns | every case |
| the skeleton left unchanged | perturbing the bones in place | every case |
| (3k, 3m): rows are tips, columns angles | transposed | every case (k < m) |
| the joint limits ignored | perturbed angles clamped to the limits | lamp-rest (7 of its angles sit at a limit) |
| bones in any order, several effectors | columns in topological order, one effector | hand-fingertips-pose, random-forest |
"""
import numpy as np

from autograder import reference
from kinlib.random_skeleton import random_skeleton

from .common import (Case, bundled, close_to, course, course_rng, first_wrong_column, posed, random_pose,
                     scale_of)
from .mistakes import kinematics_jacobian_mistakes

# The rule: autograder/grader/cases/common.py, "tolerances"; s is the effectors' tips'.
# The reference uses forward differences with h = 1e-7°. Against the exact
# derivative it is off by truncation (h/2 · |x''| ≤ 1e-7/2 · (π/180)² · s ≈
# 1.5e-11 s) plus rounding (≈ eps · s / h ≈ 2e-9 s). An absolute 1e-6 · s
# therefore accepts forward, central and analytic Jacobians alike, while a
# Jacobian in radians (57× too big) or with a stale perturbation fails.
RELATIVE_TOLERANCE = {"J": 1e-6}


def _label(b):
    def label(index):
        row, column = int(index[0]), int(index[1])
        return (f"tip of bone {int(b[row // 3])} ({'xyz'[row % 3]}) with respect to "
                f"bone {column // 3}'s θ{column % 3 + 1} (row {row}, column {column})")
    return label


def _case(name, skeleton, b, note, visible=True):
    b = np.asarray(b, dtype=int)
    expected = reference.kinematics_jacobian(skeleton, b)
    scale = scale_of(reference.transformed_tips(skeleton, b))
    return Case(id=f"kinematics_jacobian/{name}", function="kinematics_jacobian",
                args=(skeleton, b), note=note, visible=visible,
                check=close_to(expected, RELATIVE_TOLERANCE["J"] * scale, _label(b),
                               mistakes=kinematics_jacobian_mistakes, where=first_wrong_column(skeleton, b)))


def cases(rng):
    lamp, hand, tentacle = bundled("desk-lamp"), bundled("hand"), bundled("tentacle")
    result = [
        _case("lamp-rest", lamp.skeleton, lamp.ik_constraints, "the lamp at rest, its head"),
        _case("hand-fingertips-pose", posed(hand.skeleton, random_pose(rng, hand.skeleton)),
              hand.ik_constraints, "five fingertips of a posed hand"),
        _case("tentacle-tip-pose", posed(tentacle.skeleton, random_pose(rng, tentacle.skeleton)),
              tentacle.ik_constraints, "the tip of a 24-bone chain"),
    ]
    rig = course("robot-arm")
    if rig is not None:
        result.append(_case("course-robot-arm-pose",
                            posed(rig.skeleton, random_pose(course_rng(rng), rig.skeleton)),
                            [len(rig.skeleton) - 1], "the course robot arm's last bone", visible=False))
    forest = random_skeleton(rng, 9, shuffle=True)
    forest = posed(forest, random_pose(rng, forest))
    result.append(_case("random-forest", forest, rng.choice(9, size=3, replace=False),
                        "a random forest in shuffled order", visible=False))
    return result
