"""kinlib.hidden_checks: the test cells' visible call, graded only where the grader is.

The student release has no ``autograder``; these tests take it away by
putting None in ``sys.modules`` for the grader's module (as Python does for a
module it must not import), so they need no second Python.
"""
import sys

import pytest

from autograder.grader import nbgrader_checks
from kinlib import hidden_checks as hook
from kinlib.hidden_checks import GRADER_MODULE, hidden_checks


@pytest.fixture
def without_grader(monkeypatch):
    """A Python where ``autograder.grader.nbgrader_checks`` cannot be imported."""
    monkeypatch.setitem(sys.modules, GRADER_MODULE, None)
    monkeypatch.delenv("NBGRADER_EXECUTION", raising=False)
    return monkeypatch


def test_on_a_students_machine_the_call_prints_one_line_and_gives_no_score(without_grader, capsys):
    assert hidden_checks("forward_kinematics", lambda skeleton: None) is None
    printed = capsys.readouterr().out.splitlines()
    assert printed == ["forward_kinematics: the grader's cases run when your TA grades the workbook; "
                       "the check above runs the visible ones"]


def test_autograding_without_the_grader_fails_the_cell_rather_than_give_full_points(without_grader):
    # nbgrader gives full points to a test cell with no output: a kernel set up
    # without autograder must not turn every test cell into full marks.
    without_grader.setenv("NBGRADER_EXECUTION", "autograde")
    with pytest.raises(RuntimeError, match="not graded: nbgrader autogrades in a kernel without the grader"):
        hidden_checks("forward_kinematics", lambda skeleton: None)


def test_where_the_grader_is_the_call_returns_its_points(monkeypatch):
    calls = []
    monkeypatch.setattr(nbgrader_checks, "points",
                        lambda *args, **kwargs: calls.append((args, kwargs)) or 7.5)
    function = object()
    assert hidden_checks("line_search", function) == 7.5
    assert hidden_checks("line_search", function, seed=3) == 7.5
    assert calls == [(("line_search", function), {}), (("line_search", function), {"seed": 3})]


def test_a_broken_grader_is_not_mistaken_for_a_students_machine(monkeypatch):
    # autograder is there but one of its own imports fails: say so, do not print
    # "your TA grades it" and score nothing.
    def broken(name):
        error = ModuleNotFoundError("No module named 'casadi'")
        error.name = "casadi"
        raise error
    monkeypatch.setattr(hook.importlib, "import_module", broken)
    with pytest.raises(ModuleNotFoundError, match="casadi"):
        hidden_checks("forward_kinematics", None)


def test_a_blank_answer_through_the_hook_scores_0_with_the_one_line(capsys):
    def line_search(f, proj_z, z, dz, max_step):
        raise NotImplementedError()
    assert hidden_checks("line_search", line_search) == 0.0
    assert "line_search is not written yet" in capsys.readouterr().out
