"""Cases for transformed_tips: which bones, in which order, stacked how.

Branches of the spec (kinlib/assignment/transformed_tips.py), the wrong
neighbour most likely next to each, and the case that separates them:

| branch | plausible wrong neighbour | separated by |
|---|---|---|
| tip = T[b] rest_T [ℓ, 0, 0, 1] | the tail (no ℓ), the canonical frame (no rest_T), ℓ along world x | hand-pose-all-bones, lamp-head |
| stacked [x0 y0 z0 x1 ...] | a (k, 3) array, or x's first then y's | hand-rest-fingertips (k = 5), hand-pose-all-bones |
| the bones of b, in b's order, repeats kept | sorted or unique bones, the first k bones | repeated-and-unordered |
| zero-length bones | (their tip is their head; nothing special) | random-forest-* |
| b empty: shape (0,) | np.concatenate of nothing raises | no-bones |
"""
import numpy as np

from autograder import reference
from kinlib.random_skeleton import random_skeleton

from .common import (Case, bundled, close_to, course, course_rng, first_wrong_tip, posed, random_pose,
                     scale_of, tip_label)
from .mistakes import transformed_tips_mistakes

# The rule: autograder/grader/cases/common.py, "tolerances"; the scale s is the tips'.
RELATIVE_TOLERANCE = {"tips": 1e-9}   # as forward_kinematics: positions of size s to 1e-9 s


def _case(name, skeleton, b, note, visible=True):
    b = np.asarray(b, dtype=int)
    expected = reference.transformed_tips(skeleton, b)
    return Case(id=f"transformed_tips/{name}", function="transformed_tips", args=(skeleton, b),
                note=note, visible=visible,
                check=close_to(expected, RELATIVE_TOLERANCE["tips"] * scale_of(expected), tip_label(b),
                               mistakes=transformed_tips_mistakes, where=first_wrong_tip(skeleton, b)))


def cases(rng):
    hand = bundled("hand")
    hand_pose = posed(hand.skeleton, random_pose(rng, hand.skeleton))
    lamp = bundled("desk-lamp")
    lamp_pose = posed(lamp.skeleton, random_pose(rng, lamp.skeleton))
    result = [
        _case("hand-rest-fingertips", hand.skeleton, hand.ik_constraints, "fingertips at rest"),
        _case("hand-pose-all-bones", hand_pose, np.arange(len(hand_pose)), "every bone's tip"),
        _case("lamp-head", lamp_pose, lamp.ik_constraints, "one effector"),
        _case("repeated-and-unordered", hand_pose, [7, 3, 7, 0], "bones out of order, one twice"),
        _case("no-bones", hand_pose, np.zeros(0, dtype=int), "an empty b: an empty vector (3·0 entries)"),
    ]
    rig = course("ikea-lamp")
    if rig is not None:
        result.append(_case("course-ikea-lamp-pose",
                            posed(rig.skeleton, random_pose(course_rng(rng), rig.skeleton)),
                            rig.ik_constraints, "the course's lamp head", visible=False))
    for k in range(2):
        skeleton = random_skeleton(rng, 10, shuffle=True)  # includes zero-length bones
        skeleton = posed(skeleton, random_pose(rng, skeleton))
        b = rng.choice(len(skeleton), size=4, replace=False)
        result.append(_case(f"random-forest-{k}", skeleton, b,
                            "random forest, shuffled, some zero-length bones", visible=False))
    return result
