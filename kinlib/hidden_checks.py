"""hidden_checks(name, function): the test cells' call, which grades nothing on your machine.

Each autograded test cell of the workbook is::

    # forward_kinematics: the grader's cases (12 points)
    from kinlib.hidden_checks import hidden_checks
    hidden_checks("forward_kinematics", forward_kinematics)

The cell is the same everywhere, so nbgrader's checksum matches an untouched
copy; when the TA autogrades, the course's nbgrader puts the grader's call in
its place. On the student's machine the call prints one line and returns
None: the cases and the reference never leave the TA. While nbgrader
autogrades (``NBGRADER_EXECUTION=autograde``) it raises RuntimeError, so a
course set up without the grader's call scores the cell 0 and says why.
Design notes (in the course repository, not the release): docs/internals.md, section kinlib/hidden_checks.py.
"""
from __future__ import annotations

from .workbook import autograding


def hidden_checks(function_name: str, function) -> None:
    """Say that the grader's cases of ``function_name`` run when the TA grades.

    Parameters
    ----------
    function_name : str
        One of the assignment functions (``kinlib.assignment.ALL_FUNCTION_NAMES``).
    function : callable
        The notebook's version of it (the name the answer cell defines); not
        called here.

    Returns
    -------
    None
        Always: nothing is graded on the student's machine.

    Raises
    ------
    RuntimeError
        While nbgrader autogrades: the grader's call should have replaced this
        one (the course's ``nbgrader_config.py`` lacks it).
    """
    if autograding():
        raise RuntimeError(
            f"{function_name}: not graded: this test cell should have been given the grader's "
            "call at autograde; the course's nbgrader_config.py lacks it "
            "(make the course again with python -m autograder course init)")
    print(f"{function_name}: the grader's cases run when your TA grades the workbook; "
          "the check above runs the visible ones")
