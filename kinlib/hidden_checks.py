"""hidden_checks(name, function): the test cells' call, which grades nothing on your machine.

Each autograded test cell of the workbook is::

    # forward_kinematics: the grader's cases (12 points)
    from kinlib.hidden_checks import hidden_checks
    hidden_checks("forward_kinematics", forward_kinematics)

The cell is the same in the course's source notebooks, in the student release
and in what the student hands in, so nbgrader's checksum of it (taken when the
TA runs ``nbgrader generate_assignment``) matches the student's copy and
``nbgrader autograde`` logs no "checksum has changed" for a cell nobody
touched. The grader's cases are not here: when the TA autogrades, the
course's nbgrader puts the grader's call into the cell in place of this one
(a cell the student edited is first put back as released).

* **On the student's machine** the call prints one line saying the grader's
  cases run when the TA grades, and returns None. Nothing is graded here and
  nothing here can give points: the cases, their expected values and the
  reference solutions never leave the TA.
* **While nbgrader autogrades** (``NBGRADER_EXECUTION=autograde``) the call
  only runs if the course's nbgrader did not put the grader's call in (a
  course set up without it): it raises RuntimeError, so the cell scores 0 and
  says why, never the full points nbgrader gives a cell that prints nothing.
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
