"""Realistic bugs lose points on their own function only; correct variants get full marks.

The corpus lives in tests/submissions/: a correct base solution, mutants
(one bug each, patched into the base by find and replace) and alternatives
(correct in another style, each a snippet redefining one function). Besides its target, a snippet is graded on the
functions that call the target, which must keep full marks: the grader
gives them the reference in its place.
"""
import pytest

from autograder.grader.cases import POINTS
from autograder.grader.grade import grade_submission
from submissions import build

CALLERS = {  # function -> the assignment functions that call it
    "euler_angles_to_transform": ["forward_kinematics"],
    "forward_kinematics": ["transformed_tips"],
    "transformed_tips": ["kinematics_jacobian", "end_effectors_objective_and_gradient"],
    "copy_skeleton_at": ["kinematics_jacobian"],
    "kinematics_jacobian": ["end_effectors_objective_and_gradient"],
    "line_search": ["projected_gradient_descent"],
}
MUTANTS = build.snippets("mutants")
ALTERNATIVES = build.snippets("alternatives")


def _grade(tmp_path, snippet):
    path = tmp_path / f"{snippet.stem}.py"
    path.write_text(build.submission_text(snippet))
    target = build.target(snippet)
    return target, grade_submission(path, functions=[target, *CALLERS.get(target, [])])


def test_corpus_has_30_mutants_and_6_alternatives_over_all_functions():
    assert len(MUTANTS) >= 30 and len(ALTERNATIVES) >= 6
    assert {build.target(s) for s in MUTANTS} == set(POINTS)


def test_base_solution_scores_100(tmp_path):
    path = tmp_path / "base.py"
    path.write_text(build.submission_text())
    report = grade_submission(path)
    assert [(c.id, c.feedback) for c in report.cases if not c.passed] == []
    assert report.score == 100


@pytest.mark.parametrize("snippet", MUTANTS, ids=[s.stem for s in MUTANTS])
def test_mutant_loses_points_on_its_function_only(tmp_path, snippet):
    target, report = _grade(tmp_path, snippet)
    scores = report.by_function()
    assert scores[target][0] < POINTS[target], f"{snippet.stem} got full marks"
    for caller in CALLERS.get(target, []):
        assert scores[caller] == (POINTS[caller], POINTS[caller]), (
            caller, [c.feedback for c in report.cases if c.function == caller and not c.passed])
    failed = [c for c in report.cases if c.function == target and not c.passed]
    assert all(c.feedback for c in failed)


@pytest.mark.parametrize("snippet", ALTERNATIVES, ids=[s.stem for s in ALTERNATIVES])
def test_correct_alternative_gets_full_marks(tmp_path, snippet):
    target, report = _grade(tmp_path, snippet)
    failed = [(c.id, c.feedback) for c in report.cases if not c.passed]
    assert failed == []
