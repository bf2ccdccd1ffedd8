"""Cases for copy_skeleton_at: the angles land in the right bones; nothing is shared.

Branches of the spec (kinlib/assignment/copy_skeleton_at.py), the wrong neighbour most
likely next to each, and the case that separates them:

| branch | plausible wrong neighbour | separated by |
|---|---|---|
| bone i gets A[3i:3i+3] | A[i:i+3], off by one bone | lamp (angles 0, 1, 2, ... in order) |
| other fields equal to the input's | fields dropped or reset (limits, weight_index) | lamp, hand-random (field by field) |
| skeleton unchanged | xzx set on the input's bones | lamp, hand-random, random-forest |
| no array shared with the skeleton | a shallow copy (rest_T shared) | lamp, hand-random, random-forest |
| no array shared with A | xzx a view of A | lamp, hand-random, random-forest |
| angles outside the limits copied as they are | clamped to the limits | random-forest |
| A without 3m entries: ValueError | no check (a short A silently truncated) | wrong-length |
"""
import numpy as np

import kinlib
from autograder import reference
from kinlib.random_skeleton import random_skeleton
from kinlib.serialize import BONE_FIELDS

from .common import Case, Reply, bone_place, bundled, raises, random_pose

# The rule: autograder/grader/cases/common.py, "tolerances". Exact: a copy's fields
# equal the input's (and bone i's angles are A[3i:3i+3]) bit for bit.
RELATIVE_TOLERANCE = {"skeleton": 0.0}


def skeleton_equals(expected):
    """A check: the result is a list of bones equal, field by field, to ``expected``."""
    def check(reply: Reply, case):
        if reply.error:
            return False, reply.error
        got = reply.value
        if not isinstance(got, list) or len(got) != len(expected):
            return False, (f"expected a list of {len(expected)} Bone, got "
                           f"{type(got).__name__} of length {len(got) if hasattr(got, '__len__') else '?'}")
        for i, (want, bone) in enumerate(zip(expected, got)):
            if not isinstance(bone, kinlib.Bone):
                return False, f"item {i} is {bone!r:.80}, not a Bone"
            for name in BONE_FIELDS:
                if not np.array_equal(getattr(want, name), getattr(bone, name)):
                    return False, (f"bone {i} ({bone_place(expected, i)}), {name}: expected {np.asarray(getattr(want, name)).tolist()}, "
                                   f"got {np.asarray(getattr(bone, name)).tolist()}")
        if reply.inputs_changed:
            return False, "the result is right, but the input skeleton or A was changed"
        if reply.shares_input:
            return False, "the result shares arrays with the input: changing it changes the input"
        return True, "a fresh copy with the right angles"
    return check


def _case(name, skeleton, A, note, visible=True):
    return Case(id=f"copy_skeleton_at/{name}", function="copy_skeleton_at", args=(skeleton, A),
                check=skeleton_equals(reference.copy_skeleton_at(skeleton, A)), ask_shares_input=True,
                note=note, visible=visible)


def cases(rng):
    hand = bundled("hand")
    lamp = bundled("desk-lamp")
    forest = random_skeleton(rng, 9, shuffle=True)
    return [
        _case("lamp", lamp.skeleton, np.arange(3.0 * len(lamp.skeleton)), "angles 0, 1, 2, ... in order"),
        _case("hand-random", hand.skeleton, random_pose(rng, hand.skeleton), "a random pose of the hand"),
        _case("random-forest", forest, rng.uniform(-500, 500, size=3 * len(forest)),
              "angles outside the limits are copied as they are", visible=False),
        Case(id="copy_skeleton_at/wrong-length", function="copy_skeleton_at",
             args=(lamp.skeleton, np.zeros(3 * len(lamp.skeleton) + 1)), check=raises("ValueError"),
             note="A with 3m + 1 entries: ValueError"),
    ]
