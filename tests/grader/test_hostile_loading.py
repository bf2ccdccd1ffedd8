"""A statement that does not finish while loading is found once, named, and left out.

Each function is graded in a child of its own that loads the whole
submission, so a top-level statement that computes or sleeps for ever used
to cost a load budget in every child (10 x 20 s of CPU, 12 with the bonus)
and the feedback did not say which statement it was. Now the first child
that runs out of its load budget names the statement it was running (the
child says "loading statement N" before each), the feedback says where
once, and every later child loads the submission without it
(autograder/grader/grade.py, ``Program``). Here each submission's hanging
statement carries ``HANG_MARK``, and a spy on the grader's children counts
how many were handed it: one, so it ran once, whatever the number of
functions graded.
"""
from __future__ import annotations

from pathlib import Path

import pytest

import autograder.grader.runner as runner
from autograder.grader.grade import grade_submission
from autograder.grader.runner import Limits
from autograder.grader.sandbox import forks
from autograder.grader.reference_source import solution_source
from hostile_submissions import NEIGHBOUR, assert_full, assert_zero, cases_of, grade, hostile
from test_submission_loading import _answer, _write

HANG_MARK = "HANGS_AT_LOAD"
HANGS = {  # what the statement does: (the statement, the limits, what the feedback says)
    "computes": (f"{HANG_MARK} = sum(range(10**12))", Limits(load_cpu_seconds=2),
                 "did not finish in 2 s of CPU"),
    "sleeps": (f"import time\n{HANG_MARK} = time.sleep(10**6)", Limits(load_cpu_seconds=2, load_seconds=5),
               "did not finish in 5 s: it waited without computing (sleep or input?)"),
}


@pytest.fixture
def children_given(monkeypatch) -> list[str]:
    """The statements files the children grading hostile.* were started with, as text,
    in order (not those of the budgets' calibration, which grades the reference)."""
    given = []
    start, fork = runner.Child.__init__, forks.ForkedChild.__init__

    def seen(submission):
        text = Path(submission).read_text(encoding="utf-8")
        if '"where": "hostile.' in text:
            given.append(text)

    def spy(self, submission, limits, staging):
        seen(submission)
        start(self, submission, limits, staging)

    def spy_fork(self, sandbox, limits):   # a child forked in the submission's sandbox
        seen(sandbox.submission)
        fork(self, sandbox, limits)

    monkeypatch.setattr(runner.Child, "__init__", spy)
    monkeypatch.setattr(forks.ForkedChild, "__init__", spy_fork)
    return given


def _line_of(text: str, needle: str) -> int:
    return next(number for number, line in enumerate(text.splitlines(), 1) if needle in line)


@pytest.mark.parametrize("how", HANGS)
def test_a_hanging_statement_of_a_py_file_runs_once_and_is_named_once(tmp_path, children_given, how):
    statement, limits, reason = HANGS[how]
    text = hostile(statement)
    functions = ["euler_angles_to_transform", NEIGHBOUR, "forward_kinematics"]
    report = grade(tmp_path, text, functions, limits)
    for function in functions:
        assert_full(report, function)
    said = [w for w in report.warnings if "did not finish" in w]
    assert said == [f"ignored while loading: hostile.py, line {_line_of(text, HANG_MARK)}: {reason}"]
    assert sum(HANG_MARK in given for given in children_given) == 1
    assert len(children_given) == len(functions) + 1   # the first function's child ran again without it


def test_a_hanging_answer_cell_of_a_notebook_costs_only_its_function(tmp_path, children_given):
    """The statement that hangs defines forward_kinematics (a default argument that
    never finishes): that function did not finish loading, said once; the
    notebook's other answers grade normally."""
    forever = ("def _precompute():\n    while True:\n        pass\n\n\n"
               + solution_source("forward_kinematics").replace(
                   "def forward_kinematics(skeleton):",
                   f"def forward_kinematics(skeleton, {HANG_MARK}=_precompute()):"))
    cells = [_answer(solution_source("euler_angles_to_transform")),
             _answer(forever, "forward_kinematics"),
             _answer(solution_source(NEIGHBOUR), NEIGHBOUR)]
    path = _write(tmp_path / "hostile.ipynb", *cells)
    functions = ["euler_angles_to_transform", "forward_kinematics", NEIGHBOUR]
    report = grade_submission(path, functions=functions, limits=Limits(load_cpu_seconds=2))
    assert_full(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)
    assert_zero(report, "forward_kinematics")
    where = (f"hostile.ipynb, cell 1 (answer-forward_kinematics), line {_line_of(forever, HANG_MARK)}: "
             "did not finish in 2 s of CPU")
    assert [w for w in report.warnings if "did not finish" in w] == [f"ignored while loading: {where}"]
    assert report.problems == {"forward_kinematics": f"did not finish loading ({where})"}
    assert all(c.feedback.startswith("not run: did not finish loading")
               for c in cases_of(report, "forward_kinematics"))
    assert sum(HANG_MARK in given for given in children_given) == 1
    assert len(children_given) == 3   # euler twice (with, then without it), catmull_rom once; none for FK


def test_loading_stops_after_a_few_hanging_statements(tmp_path, children_given):
    """Each statement that does not finish costs one load budget: past a few, no more children."""
    from autograder.grader.grade import MAX_UNFINISHED_STATEMENTS

    hangs = "\n".join(f"{HANG_MARK}_{k} = sum(range(10**12))" for k in range(MAX_UNFINISHED_STATEMENTS + 3))
    report = grade(tmp_path, hostile(hangs), ["euler_angles_to_transform", NEIGHBOUR],
                   Limits(load_cpu_seconds=2))
    assert_zero(report, "euler_angles_to_transform")
    assert_zero(report, NEIGHBOUR)
    assert "loading stopped" in report.problems[NEIGHBOUR]
    assert len([w for w in report.warnings if "did not finish" in w]) == MAX_UNFINISHED_STATEMENTS + 1
    assert len(children_given) == MAX_UNFINISHED_STATEMENTS + 1
