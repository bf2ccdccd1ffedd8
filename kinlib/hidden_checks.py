"""hidden_checks(name, function): the grader's cases of a test cell, run only where the grader is.

Each autograded test cell of the workbook ends with this call::

    # forward_kinematics: the grader's cases (12 points)
    from kinlib.hidden_checks import hidden_checks
    hidden_checks("forward_kinematics", forward_kinematics)

The cell is the same in the course's source notebooks, in the student release
and in what the student hands in, so nbgrader's checksum of it (taken when the
TA runs ``nbgrader generate_assignment``) matches the student's copy and
``nbgrader autograde`` logs no "checksum has changed" for a cell nobody
touched. A cell the student edited still differs: nbgrader warns and puts the
source's cell back, as for any read-only cell.

What the call does depends on where it runs:

* **On the student's machine** (the release has no ``autograder``): it prints
  one line saying the grader's cases run when the TA grades, and returns
  None. Nothing is graded here, and nothing here can give points: the cases,
  their expected values and the reference solutions are all in
  ``autograder``, which never leaves the TA.
* **Where** ``autograder`` **is installed** (nbgrader's autograde kernel on the
  TA's machine, or the course's source notebooks): it returns
  ``autograder.grader.nbgrader_checks.points(name, function)``, the function's
  score on the grader's cases, which nbgrader reads as the cell's partial
  credit.
* **While nbgrader autogrades without** ``autograder`` (a kernel set up
  wrongly): it raises RuntimeError, so the cell scores 0 and says why, never
  full points for a cell that ran no case.
"""
from __future__ import annotations

import importlib

from .workbook import autograding

GRADER_MODULE = "autograder.grader.nbgrader_checks"   # the TA's; not in the student release


def _grader():
    """The grader's ``nbgrader_checks`` module, or None where ``autograder`` is not installed."""
    try:
        return importlib.import_module(GRADER_MODULE)
    except ModuleNotFoundError as error:
        if error.name not in ("autograder", "autograder.grader", GRADER_MODULE):
            raise   # autograder is there but broken: say so rather than hide it
        return None


def hidden_checks(function_name: str, function, seed: int | None = None) -> float | None:
    """The score of ``function`` on the grader's cases of ``function_name``, where the grader is.

    Parameters
    ----------
    function_name : str
        One of the assignment functions (``kinlib.assignment.ALL_FUNCTION_NAMES``).
    function : callable
        The notebook's version of it (the name the answer cell defines).
    seed : int, optional
        The seed of the grader's random cases; its default where None.

    Returns
    -------
    float or None
        The points the function earns (the cell's partial credit for
        nbgrader), or None on a machine without ``autograder``, where nothing
        is graded.

    Raises
    ------
    RuntimeError
        While nbgrader autogrades (``NBGRADER_EXECUTION=autograde``) in a
        kernel that cannot import ``autograder``.
    """
    grader = _grader()
    if grader is None:
        if autograding():
            raise RuntimeError(
                f"{function_name}: not graded: nbgrader autogrades in a kernel without the grader "
                f"(cannot import {GRADER_MODULE}); autograde in the course's kernel "
                "(python -m autograder course init)")
        print(f"{function_name}: the grader's cases run when your TA grades the workbook; "
              "the check above runs the visible ones")
        return None
    if seed is None:
        return grader.points(function_name, function)
    return grader.points(function_name, function, seed=seed)
