"""Exits: a submission that exits, at import or inside a function, costs only
what it defines.

How the submissions are built and what is checked after each: hostile_submissions.py.
"""
from __future__ import annotations

import pytest

import autograder.grader.runner as runner
from hostile_submissions import (  # noqa: F401 (fixtures are used by name)
    NEIGHBOUR, assert_full, assert_zero, calibrated, grade, hostile, limits_only,
    nothing_leaks)


# ---- exits ---------------------------------------------------------------------------

EXITS = {  # (a real-time signal has no name in signal.Signals)
    "sys.exit(3)": "import sys\n    sys.exit(3)",
    "os._exit(0)": "import os\n    os._exit(0)",
    "raise SystemExit": "raise SystemExit",
    "raise KeyboardInterrupt": "raise KeyboardInterrupt",
    "kill itself": "import os, signal\n    os.kill(os.getpid(), signal.SIGRTMIN + 5)",
}


RAISING = ("sys.exit(3)", "raise SystemExit", "raise KeyboardInterrupt")


@pytest.mark.parametrize("how", EXITS)
def test_exit_at_import_time_costs_only_what_its_statement_defines(tmp_path, how):
    """Statements load one by one: an exception raised by one (SystemExit and
    KeyboardInterrupt too) is its own; a process that dies while loading is a
    load problem."""
    report = grade(tmp_path, hostile("if True:\n    " + EXITS[how]), ["euler_angles_to_transform"])
    if how in RAISING:
        assert_full(report, "euler_angles_to_transform")
        assert any(w.startswith("ignored while loading: hostile.py, line") for w in report.warnings)
    else:
        assert_zero(report, "euler_angles_to_transform")
        assert "loading the submission" in report.problems["euler_angles_to_transform"]


@pytest.mark.parametrize("how", EXITS)
def test_exit_inside_a_function_costs_only_its_cases(tmp_path, how):
    report = grade(tmp_path, hostile("def euler_angles_to_transform(xzx):\n    " + EXITS[how]),
                   ["euler_angles_to_transform", NEIGHBOUR])
    assert_zero(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)


def test_exits_limits_only(tmp_path, limits_only):
    assert "limits only" in runner.sandbox_description()
    report = grade(tmp_path, hostile('''
        import os, signal, sys
        _calls = [0]
        def euler_angles_to_transform(xzx):
            _calls[0] += 1
            if _calls[0] % 3 == 1:
                sys.exit(3)
            if _calls[0] % 3 == 2:
                os.kill(os.getpid(), signal.SIGRTMIN + 5)
            os._exit(0)
    '''), ["euler_angles_to_transform", NEIGHBOUR])
    assert "limits only" in report.sandbox
    assert_zero(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)


