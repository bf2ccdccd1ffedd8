"""Cases for forward_kinematics: chains, trees, shuffled bone order, roots that move.

Branches of the spec (kinlib/assignment/forward_kinematics.py), the wrong
neighbour most likely next to each, and the case that separates them:

| branch | plausible wrong neighbour | separated by |
|---|---|---|
| a root: T = rest_T E rest_T⁻¹ (its own angles apply) | a root's T = identity | single-root-bone-with-angles, robot-arm-keyframe-pose |
| a child: T[p] @ rest_T E rest_T⁻¹ | local @ T[p] (wrong side), rest_T⁻¹ left out or on the wrong side | hand-random-pose, tentacle-random-pose |
| a parent listed after its child | one pass in list order (the parent's T not yet known) | hand-random-pose-shuffled, tentacle-listed-tip-first |
| a chain as long as the skeleton | a depth guard that stops one bone short (``>=`` for ``>``) | tentacle-listed-tip-first, single-root-bone-with-angles |
| several roots | only bone 0 treated as a root | random-forest-* |
| all angles zero: identities | (any of the above give identities too) | hand-rest (a sanity check, not a separator) |
"""
import numpy as np

import kinlib
from autograder import reference
from kinlib.random_skeleton import permute_bones, random_skeleton

from .common import (Case, bone_label, bundled, close_to, course, course_rng, first_wrong_bone,
                     keyframe_pose, posed,
                     random_pose, scale_of, shuffled)
from .mistakes import forward_kinematics_mistakes

# The rule: autograder/grader/cases/common.py, "tolerances"; the scale s is that of
# the translations. T holds rotations (entries <= 1) and translations up to s:
# products of ~depth 4x4 matrices round to about depth * 1e-16 * s, so an
# absolute 1e-9 * s accepts any correct evaluation order and rejects bugs,
# which move bones by far more than a nanometre per metre.
RELATIVE_TOLERANCE = {"T": 1e-9}


def _case(name, skeleton, note, visible=True):
    expected = reference.forward_kinematics(skeleton)
    return Case(id=f"forward_kinematics/{name}", function="forward_kinematics",
                args=(skeleton,), note=note, visible=visible,
                check=close_to(expected, RELATIVE_TOLERANCE["T"] * scale_of(expected[:, :3, 3]), bone_label,
                               mistakes=forward_kinematics_mistakes, where=first_wrong_bone(skeleton)))


def cases(rng):
    result = []
    single = [kinlib.Bone(parent_index=-1, rest_T=np.eye(4), length=1.0, xzx=[10, 20, 30])]
    result.append(_case("single-root-bone-with-angles", single,
                        "one bone: its own angles apply at the root"))
    hand = bundled("hand")
    result.append(_case("hand-rest", hand.skeleton, "all angles zero: identities"))
    arm = bundled("robot-arm")
    result.append(_case("robot-arm-keyframe-pose", posed(arm.skeleton, keyframe_pose(arm, 1.3)),
                        "robot arm posed by its animation at t = 1.3 s"))
    hand_pose = posed(hand.skeleton, random_pose(rng, hand.skeleton))
    result.append(_case("hand-random-pose", hand_pose, "the hand (a tree) in a random pose"))
    result.append(_case("hand-random-pose-shuffled", shuffled(rng, hand_pose),
                        "the same hand, bones listed in a random order (parents after children)"))
    tentacle = bundled("tentacle")
    tentacle_pose = posed(tentacle.skeleton, random_pose(rng, tentacle.skeleton))
    result.append(_case("tentacle-random-pose", tentacle_pose, "a chain of 24 bones"))
    result.append(_case("tentacle-listed-tip-first",
                        permute_bones(tentacle_pose, np.arange(len(tentacle_pose))[::-1]),
                        "the same chain listed from its tip to its root: every parent comes later"))
    for name in ("robot-arm", "ikea-lamp"):
        rig = course(name)
        if rig is not None:
            result.append(_case(f"course-{name}-random-pose",
                                posed(rig.skeleton, random_pose(course_rng(rng), rig.skeleton)),
                                f"the course's {name} in a random pose", visible=False))
    for k in range(3):
        skeleton = random_skeleton(rng, int(rng.integers(5, 16)), shuffle=True)
        skeleton = posed(skeleton, random_pose(rng, skeleton))
        result.append(_case(f"random-forest-{k}", skeleton,
                            "a random forest in shuffled order (several roots possible)", visible=False))
    return result
