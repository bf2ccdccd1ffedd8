"""Scores do not depend on how busy the machine is (issue 13).

The limits are CPU budgets measured in the same run (autograder/grader/budgets.py),
so a correct submission gets 100 while every core is kept busy, and a slow
one loses exactly the cases whose budget it used up. A case stopped by the
wall-clock hang guard with budget left is never a zero: it runs again, and
if it still cannot finish, the submission is "not graded" and the CLI says
how to regrade it.

The load: twice as many spinning processes as this process may use cores,
started by the fixture (each also ends itself after LOAD_SECONDS, should the
test run be killed) and always stopped in its teardown.
"""
from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
import time

import pytest

import autograder.grader.budgets as budgets
import autograder.grader.limits as limits_module   # the wall guard's constants
import autograder.grader.runner as runner
from autograder.grader import cli
from autograder.grader.budgets import FLOOR, budgets_for
from autograder.grader.cases import DEFAULT_SEED, cases_for, points_of
from autograder.grader.grade import grade_submission
from autograder.grader.reference_source import solution_source
from conftest import REPO
from kinlib.assignment import ALL_FUNCTION_NAMES, FUNCTION_NAMES
from reference_submission import reference_submission_text
from submissions.build import snippets, submission_text, target

LOAD_SECONDS = 600   # a spinner's own end, should the test run die before its teardown
SPIN = ("import time\n"
        f"end = time.monotonic() + {LOAD_SECONDS}\n"
        "while time.monotonic() < end:\n"
        "    pass\n")
HAND_BONES = 20      # the slow submission is slow only on the hand (kinlib's bundled "hand" rig)


def _cpu_ticks(pid: int) -> int:
    with open(f"/proc/{pid}/stat") as file:
        fields = file.read().rsplit(")", 1)[1].split()
    return int(fields[11]) + int(fields[12])


@pytest.fixture
def every_core_busy():
    """2 x cores processes spinning; yields when each of them has run."""
    cores = len(os.sched_getaffinity(0))
    spinners = []
    try:
        for _ in range(2 * cores):
            spinners.append(subprocess.Popen([sys.executable, "-c", SPIN],
                                             stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL))
        deadline = time.monotonic() + 60
        while not all(_cpu_ticks(p.pid) > 0 for p in spinners):   # a state: each one is running
            assert time.monotonic() < deadline, "the load generator did not start"
            time.sleep(0.05)
        yield len(spinners)
        assert all(p.poll() is None for p in spinners), "a spinner stopped during the test"
    finally:
        for process in spinners:
            process.kill()
        for process in spinners:
            process.wait()


def _slow_submission() -> str:
    """The reference, but copy_skeleton_at computes on the hand for 3 x the budget floor first."""
    return reference_submission_text() + f'''

import time as _time
_correct_copy_skeleton_at = copy_skeleton_at


def copy_skeleton_at(skeleton, A):
    if len(skeleton) == {HAND_BONES}:
        started = _time.process_time()
        while _time.process_time() - started < {3 * FLOOR}:   # CPU work, beyond any budget here
            pass
    return _correct_copy_skeleton_at(skeleton, A)
'''


def test_scores_under_load_are_the_idle_scores(tmp_path, every_core_busy, monkeypatch):
    monkeypatch.setattr(budgets, "_MEASURED", {})   # the budgets are measured under this load too,
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))   # not read from an earlier run's cache
    started = time.monotonic()
    reference_path = tmp_path / "reference.py"
    reference_path.write_text(reference_submission_text())
    report = grade_submission(reference_path, bonus=())   # the assignment functions (it has no bonus)
    failed = [(c.id, c.feedback[:200]) for c in report.cases if not c.passed]
    assert failed == [] and report.not_graded == []
    assert report.score == 100

    for path in snippets("alternatives"):
        function = target(path)
        submission = tmp_path / path.name
        submission.write_text(submission_text(path))
        alternative = grade_submission(submission, functions=[function])
        failed = [(c.id, c.feedback[:200]) for c in alternative.cases if not c.passed]
        assert failed == [] and alternative.not_graded == [], path.name
        assert alternative.by_function()[function] == report.by_function()[function]

    slow_path = tmp_path / "slow.py"
    slow_path.write_text(_slow_submission())
    slow = grade_submission(slow_path, functions=["copy_skeleton_at"])
    on_the_hand = {case.id for case in cases_for("copy_skeleton_at", DEFAULT_SEED)
                   if len(case.args[0]) == HAND_BONES}
    assert on_the_hand
    assert {c.id for c in slow.cases if not c.passed} == on_the_hand
    assert slow.not_graded == []
    lost = sum(c.max_points for c in slow.cases if c.id in on_the_hand)
    assert slow.score == pytest.approx(slow.max_score - lost, abs=1e-9)
    for case in slow.cases:
        if case.id in on_the_hand:
            assert "used up its CPU budget" in case.feedback and "the reference's" in case.feedback
            assert case.budget <= case.cpu_seconds < 3 * FLOOR
    print(f"\nunder a load of {every_core_busy} spinners: reference, {len(snippets('alternatives'))} "
          f"alternatives and the slow submission graded in {time.monotonic() - started:.0f} s")


def test_nbgrader_front_end_under_load_gives_full_marks(every_core_busy, monkeypatch):
    """The in-kernel front end on the reference: its budgets are measured under the load too."""
    from autograder import reference
    from autograder.grader import nbgrader_checks
    monkeypatch.setattr(nbgrader_checks, "_BUDGETS", {})
    name = "projected_gradient_descent"   # its hand case lost points to the old 5 s wall limit
    results = nbgrader_checks.run_cases(name, getattr(reference, name))
    assert [(r.id, r.feedback[:200]) for r in results if not r.passed] == []
    assert all(r.graded and 0 <= r.cpu_seconds <= r.budget for r in results)
    assert nbgrader_checks.score_of(results) == points_of(name)


# ---- a wall-clock expiry is never a zero --------------------------------------------

def _sleeping_submission(seconds: float) -> str:
    """Only euler_angles_to_transform, the reference's, sleeping ``seconds`` on its all-zero case.

    The other functions are left out on purpose: the tests below shrink the wall guard
    of every case to 1 s, and on a busy machine (load 15 on 2 cores, seen in CI) the
    heaviest cases of the others then hit it too and were not graded as well.
    """
    return solution_source("euler_angles_to_transform") + f'''

import time as _time
_correct_euler = euler_angles_to_transform


def euler_angles_to_transform(xzx):
    if not any(xzx):
        _time.sleep({seconds})
    return _correct_euler(xzx)
'''


@pytest.fixture
def sleeping_counts_as_busy(monkeypatch):
    """Make the grader read any wait as a busy machine (never as a hang), with a 1 s
    wall guard: a sleep then stands for a process that waits for a CPU."""
    budgets_for(ALL_FUNCTION_NAMES, DEFAULT_SEED)   # measured first, with the real guards
    monkeypatch.setattr(runner, "IDLE_SHARE", 2.0)
    monkeypatch.setattr(limits_module, "MIN_WALL_GUARD", 1.0)
    monkeypatch.setattr(limits_module, "WALL_FACTOR", 0.0)


def test_a_case_stopped_by_the_wall_guard_runs_again(tmp_path, sleeping_counts_as_busy):
    path = tmp_path / "late.py"
    path.write_text(_sleeping_submission(1.5))   # over the 1 s guard, within the second try's 2 s
    report = grade_submission(path, functions=["euler_angles_to_transform"])
    assert report.not_graded == []
    assert report.score == report.max_score


def test_a_case_that_never_finishes_in_time_is_not_graded_and_the_cli_says_regrade(
        tmp_path, sleeping_counts_as_busy, capsys):
    path = tmp_path / "late.py"
    path.write_text(_sleeping_submission(1000))
    report = grade_submission(path, functions=["euler_angles_to_transform"])
    assert report.not_graded == ["euler_angles_to_transform/zero"]
    [case] = [c for c in report.cases if not c.graded]
    assert case.feedback.startswith("not graded: the grading machine was too busy — regrade")
    assert "not graded" in report.gradescope()["output"]

    out = tmp_path / "out"
    assert cli.main(["grade", str(path), "--out", str(out), "--quiet"]) == cli.NOT_GRADED
    assert "NOT GRADED" in capsys.readouterr().err
    assert not (out / "late" / "results.json").exists()
    assert json.loads((out / "late" / "not-graded.json").read_text())["extra_data"]["not_graded"] == [
        "euler_angles_to_transform/zero"]
    rows = list(csv.DictReader(open(out / "grades.csv")))
    assert [(r["submission"], r["automatic_score"]) for r in rows] == [("late", "not graded")]
    regrade = out / "regrade.txt"
    assert regrade.read_text() == f"late\t{path.resolve()}\n"

    # the machine is quiet again (here: the submission no longer waits); --regrade updates the row
    path.write_text(_sleeping_submission(0))
    assert cli.main(["grade", "--regrade", str(regrade), "--out", str(out), "--quiet"]) == 0
    rows = list(csv.DictReader(open(out / "grades.csv")))
    assert [(r["submission"], float(r["automatic_score"])) for r in rows] == [
        ("late", float(points_of("euler_angles_to_transform")))]
    assert (out / "late" / "results.json").exists() and not (out / "late" / "not-graded.json").exists()
    assert not regrade.exists()
