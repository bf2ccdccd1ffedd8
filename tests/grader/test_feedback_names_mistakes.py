"""Feedback that teaches: a wrong answer equal to a known mistake is told which one.

The mistakes are recomputed from the case's own input with the reference's
building blocks (autograder/grader/cases/mistakes.py); the corpus mutants are the
students who made them.
"""
import copy
import re

import numpy as np
import pytest

import kinlib
from autograder.grader.cases.common import bone_place, first_wrong_column, first_wrong_tip, first_wrong_vertex

from autograder.grader.nbgrader_checks import run_cases
from submissions import build

NAMED = {   # corpus mutant -> the words its feedback must contain
    "euler_order_reversed": "the three turns in the opposite order",
    "euler_radians": "the angles taken as radians",
    "euler_bend_about_y": "the bend about y instead of z",
    "euler_left_handed_twist": "rotations turning the other way",
    "fk_local_times_parent": "the parent's pose multiplied on the wrong side",
    "fk_rest_inverse_wrong_side": "rest_T⁻¹ on the wrong side",
    "fk_missing_rest_inverse": "no rest_T⁻¹",
    "fk_root_angles_ignored": "a root's own angles left out",
    "tips_at_tail": "the tails of the bones, not their tips",
    "tips_canonical_frame": "T · (ℓ, 0, 0, 1) without rest_T",
    "tips_length_along_world_x": "the length added along the world's x axis",
    "lbs_T_transposed": "each T applied transposed",
    "lbs_ignores_weight_index": "the bone's position in the list used as its column of W",
    "lbs_renormalises_weights": "the weights renormalised per vertex",
    "jac_per_radian": "derivatives per radian, not per degree",
    "jac_central_difference_over_h": "twice the derivative",
}
PLACE = {   # corpus mutant -> what the first line of each failed case's feedback names
    "fk_local_times_parent": r"^bone \d+ \((a root|child of bone \d+, whose pose is right; \w+ levels? below root \d+)\), "
                             r"row \d, column \d: .*; \d+ of \d+ bones are wrong$",
    "tips_length_along_world_x": r"^tip of bone \d+ \((a root|child of bone \d+, \w+ levels? below root \d+); "
                                 r"entry \d+, [xyz]\): .*; \d+ of \d+ tips are wrong$",
    "lbs_T_transposed": r"^vertex \d+ \(weighted most \([\d.e-]+\) to bone \d+, (a root|child of bone \d+, \w+ "
                        r"levels? below root \d+)\), [xyz]: .*; \d+ of \d+ vertices are wrong$",
    "jac_per_radian": r"^column \d+, bone \d+'s θ[123] \(bone \d+: (a root|child of bone \d+, \w+ levels? below "
                      r"root \d+)\), row \d+ \(tip of bone \d+, [xyz]\): .*; \d+ of \d+ columns are wrong$",
    "copy_shares_A": None,   # equal values: the feedback is about sharing, not a bone
}
SNIPPETS = {snippet.stem: snippet for snippet in build.snippets("mutants")}


def _feedback(snippet) -> list[str]:
    namespace = {"__name__": "submission"}
    exec(compile(build.submission_text(snippet), snippet.name, "exec"), namespace)
    target = build.target(snippet)
    return [r.feedback for r in run_cases(target, namespace[target]) if not r.passed]


@pytest.mark.parametrize("mutant", sorted(NAMED))
def test_a_known_mistake_is_named_in_the_feedback(mutant):
    failed = _feedback(SNIPPETS[mutant])
    assert failed, mutant
    named = [f for f in failed if f"This matches a known mistake: {NAMED[mutant]}" in f]
    assert named, failed[:3]
    others = {line for f in failed for line in f.splitlines() if line.startswith("This matches")}
    assert all(NAMED[mutant] in line for line in others), others   # never a wrong diagnosis


@pytest.mark.parametrize("mutant", ["fk_parents_first_single_pass", "fk_one_sweep_too_few", "jac_perturbation_not_reset",
                                    "lbs_one_bone_per_column", "lbs_skips_column_zero", "lbs_minus_one_not_skipped"])
def test_an_unknown_mistake_gets_the_numbers_only(mutant):
    failed = _feedback(SNIPPETS[mutant])
    assert failed, mutant
    assert not any("known mistake" in f for f in failed), [f for f in failed if "known mistake" in f]


@pytest.mark.parametrize("mutant", sorted(m for m in PLACE if PLACE[m]))
def test_per_bone_feedback_names_the_first_wrong_bone_by_its_place_in_the_tree(mutant):
    """Errors flow down to the children: the feedback points at the first bone that
    is wrong while its parent is right (the worst entry is often a leaf far below),
    and says where it is: a root, or whose child and how far below which root."""
    first_lines = [f.splitlines()[0] for f in _feedback(SNIPPETS[mutant])]
    assert first_lines and all(re.match(PLACE[mutant], line) for line in first_lines), first_lines


def _chain(parents):
    """Bones with these parents, unit length along x."""
    rest = np.eye(4)
    rest[0, 3] = 1.0
    return [kinlib.Bone(parent_index=p, weight_index=i, rest_T=rest if p >= 0 else np.eye(4), length=1.0)
            for i, p in enumerate(parents)]


def test_a_bones_place_counts_the_levels_to_its_root():
    forest = _chain([-1, 0, 1, 2, -1, 4, 1])
    assert [bone_place(forest, i) for i in (0, 1, 2, 3, 5, 6)] == [
        "a root", "child of bone 0, one level below root 0", "child of bone 1, two levels below root 0",
        "child of bone 2, three levels below root 0", "child of bone 4, one level below root 4",
        "child of bone 1, two levels below root 0"]


def test_the_first_wrong_tip_vertex_and_column_are_the_highest_wrong_in_the_tree():
    forest = _chain([2, -1, 1, 2])          # bone 1 is the root, 2 its child, 0 and 3 below 2
    tips = np.arange(12.0)
    got = tips.copy()
    got[[1, 7, 10]] += 1.0                  # tips of bones 3 (k=0), 0 (k=2) and 2 (k=3) wrong
    line = first_wrong_tip(forest, [3, 1, 0, 2])(tips, got, 1e-9)
    assert line.startswith("tip of bone 2 (child of bone 1, one level below root 1; entry 10, y): "
                           "expected 10, got 11") and line.endswith("3 of 4 tips are wrong")
    W = np.array([[0.2, 0.7, 0.1, 0.0], [0.0, 0.0, 0.1, 0.9]])
    V = np.zeros((2, 3))
    line = first_wrong_vertex(forest, W)(V, V + [[0, 0, 0], [0, 0, 2]], 1e-9)
    assert line.startswith("vertex 1 (weighted most (0.9) to bone 3, child of bone 2, two levels below root 1), z:")
    assert line.endswith("1 of 2 vertices are wrong")
    J = np.zeros((6, 12))
    wrong = J.copy()
    wrong[4, [2, 7, 10]] = 1.0              # bone 0's θ3, bone 2's θ2, bone 3's θ2
    line = first_wrong_column(forest, [3, 0])(J, wrong, 1e-9)
    assert line.startswith("column 7, bone 2's θ2 (bone 2: child of bone 1, one level below root 1), "
                           "row 4 (tip of bone 0, y): expected 0, got 1")
    assert line.endswith("3 of 12 columns are wrong")


def test_copy_skeleton_at_names_the_wrong_bones_place():
    def off_by_one(skeleton, A):   # bone i gets A[i:i+3], not A[3i:3i+3]
        A = np.asarray(A, dtype=float)
        if A.shape != (3 * len(skeleton),):
            raise ValueError("A must have 3m entries")
        bones = copy.deepcopy(skeleton)
        for i, bone in enumerate(bones):
            bone.xzx = A[i:i + 3].copy()
        return bones
    failed = [r.feedback for r in run_cases("copy_skeleton_at", off_by_one) if not r.passed]
    assert failed and all(re.match(r"bone \d+ \((a root|child of bone \d+, \w+ levels? below root \d+)\), xzx:", f)
                          for f in failed), failed
