"""nbgrader's front end in process: ``points``, ``check`` and ``run_cases``.

The real nbgrader course (the workbook's own notebooks, released, filled in
by a student, submitted, autograded and compared with the CLI function by
function) is tests/workbook/test_student_robot.py.
"""
import sys

import pytest

from autograder.grader import nbgrader_checks
from autograder.grader.cases import POINTS
from autograder.distribute import workbook_cells
from autograder.grader.reference_source import solution_source
from kinlib.assignment import FUNCTION_NAMES

LINE_SEARCH_BUG = ("line_search", "< energy", "<= energy")


# ---- the in-process runner on its own (no nbgrader) -----------------------------

def _namespace(bug=None) -> dict:
    namespace = {"__name__": "__main__"}
    for name in FUNCTION_NAMES:
        text = solution_source(name)
        if bug and bug[0] == name:
            text = text.replace(bug[1], bug[2])
        exec(compile(text, f"<{name}>", "exec"), namespace)
    return namespace


def test_check_passes_the_reference_and_restores_the_globals(capsys):
    namespace = _namespace()
    before = dict(namespace)
    import kinlib.assignment as stubs
    stubs_before = {name: getattr(stubs, name) for name in FUNCTION_NAMES}
    assert nbgrader_checks.check("transformed_tips", namespace["transformed_tips"]) == (
        POINTS["transformed_tips"], POINTS["transformed_tips"])
    assert "transformed_tips: 8 / 8 points" in capsys.readouterr().out
    assert namespace == before
    assert {name: getattr(stubs, name) for name in FUNCTION_NAMES} == stubs_before


def test_check_raises_with_the_feedback_and_points_gives_partial_credit(capsys):
    namespace = _namespace(LINE_SEARCH_BUG)
    with pytest.raises(AssertionError, match="line_search/projection-makes-it-flat"):
        nbgrader_checks.check("line_search", namespace["line_search"])
    score = nbgrader_checks.points("line_search", namespace["line_search"], show=False)
    assert 0 < score < POINTS["line_search"]
    assert capsys.readouterr().out.count("FAIL") == 1   # the table of check() only


@pytest.mark.filterwarnings("ignore:a warning")
def test_what_the_function_prints_stays_out_of_the_cell(capsys):
    def euler_angles_to_transform(xzx):
        print("debugging", xzx)
        print("to stderr", file=sys.stderr)
        import warnings
        warnings.warn("a warning")
        return namespace["euler_angles_to_transform"](xzx)

    namespace = _namespace()
    results = nbgrader_checks.run_cases("euler_angles_to_transform", euler_angles_to_transform)
    assert all(r.passed for r in results)
    assert "debugging" in results[0].output and "to stderr" in results[0].output
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""


def test_a_missing_function_and_a_hanging_one_cost_their_cases():
    results = nbgrader_checks.run_cases("line_search", None)
    assert results and not any(r.passed for r in results)
    assert "does not define line_search()" in results[0].feedback

    from autograder.grader.budgets import Budget
    from autograder.grader.cases import cases_for
    from autograder.grader.runner import Limits

    def copy_skeleton_at(skeleton, A):
        while True:
            pass

    # a 0.2 s CPU budget per case (as if the reference took none), 0.3 s in all
    budgets = {case.id: Budget(0.0, 0.2) for case in cases_for("copy_skeleton_at")}
    results = nbgrader_checks.run_cases("copy_skeleton_at", copy_skeleton_at,
                                       limits=Limits(function_seconds=0.3), budgets=budgets)
    assert not any(r.passed for r in results)
    assert "used up its CPU budget" in results[0].feedback and "budget is 0.2 s" in results[0].feedback
    # SIGPROF comes from the kernel's tick-sampled CPU accounting, process_time
    # from the scheduler's exact clock: under load the timer may fire a few
    # ticks (of 4-10 ms) before the exact clock reaches 0.2 s (seen: 0.184 s).
    assert results[0].graded and results[0].cpu_seconds >= 0.2 - 0.05
    assert any(r.feedback.startswith("not run:") for r in results)


def test_test_cell_source_is_a_visible_call_of_the_hook_with_no_hidden_part():
    text = workbook_cells.test_cell_source("forward_kinematics")
    assert text.splitlines() == [
        "# forward_kinematics: the grader's cases (12 points)",
        "from kinlib.hidden_checks import hidden_checks",
        'hidden_checks("forward_kinematics", forward_kinematics)']
    assert "HIDDEN" not in text and "nbgrader_checks" not in text
    with pytest.raises(ValueError):
        workbook_cells.test_cell_source("no_such_function")


def test_an_untouched_answer_cell_is_not_written_yet_and_costs_no_calibration(monkeypatch, tmp_path):
    """A blank student's stub gets the CLI's "not written yet" at once: no
    reference is timed for it (that cost seconds of CPU per function)."""
    def defined(body: str):
        cell = tmp_path / f"cell-{len(list(tmp_path.iterdir()))}.py"   # a kernel keeps cell sources too
        cell.write_text(f"def line_search(f, proj_z, z, dz, max_step):\n    {body}\n")
        namespace = {}
        exec(compile(cell.read_text(), str(cell), "exec"), namespace)
        return namespace["line_search"]

    def no_calibration(*args, **kwargs):
        raise AssertionError("calibrated the reference")

    monkeypatch.setattr(nbgrader_checks, "budgets_in_process", no_calibration)
    results = nbgrader_checks.run_cases("line_search", defined("raise NotImplementedError()"))
    assert results and not any(r.passed for r in results)
    assert all("line_search is not written yet" in r.feedback for r in results)
    with pytest.raises(AssertionError, match="calibrated"):   # a written answer is timed as before
        nbgrader_checks.run_cases("line_search", defined("return 0.0"))
