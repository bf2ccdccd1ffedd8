"""Feedback that teaches: a wrong answer equal to a known mistake is told which one.

The mistakes are recomputed from the case's own input with the reference's
building blocks (autograder/grader/cases/mistakes.py); the corpus mutants are the
students who made them.
"""
import pytest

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


def test_an_unknown_mistake_gets_the_numbers_only():
    assert not any("known mistake" in f for f in _feedback(SNIPPETS["fk_parents_first_single_pass"]))


def test_forward_kinematics_names_the_first_wrong_bone_in_the_tree():
    """Errors flow down to the children: the feedback points at the first bone that
    is wrong while its parent is right (the worst entry is often a leaf far below)."""
    failed = _feedback(SNIPPETS["fk_local_times_parent"])
    first_lines = [f.splitlines()[0] for f in failed]
    assert all(("(a root)" in line or "whose pose is right" in line) and " bones are wrong" in line
               for line in first_lines), first_lines
