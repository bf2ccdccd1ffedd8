"""The assignment functions, written down once: every list of them is read from here.

One row per function (``FUNCTIONS``), in the order a student meets them (the
assignment's, then the bonus ones of notebook 08). The order is part of the
grade: the grader seeds each function's random cases with its place in
``FUNCTIONS``, so a new function is added at the end and changes no other
function's cases (docs/add-an-assignment-function.md). ``kinlib.assignment``'s
``FUNCTION_NAMES`` (the assignment's), ``BONUS_FUNCTION_NAMES`` and
``ALL_FUNCTION_NAMES`` keep the table's order; the stubs, the references, the
points and the README's tables are all read from here.

This module imports nothing of the workbook: students get it (the points are
no secret; the README states them), and ``kinlib`` must not import the grader.

Design notes: docs/internals.md, section kinlib/assignment/functions.py.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class AssignmentFunction:
    """One assignment function: where a student writes it and what it is worth.

    Parameters
    ----------
    name : str
        The function's name; also the name of its stub
        (``kinlib/assignment/NAME.py``), its reference
        (``autograder/reference/NAME.py``) and its cases
        (``autograder/grader/cases/NAME.py``).
    notebook : str
        The notebook a student writes it in, relative to ``notebooks/``.
    points : int
        What its cases are worth together. The assignment's add up to 100;
        a bonus function's are counted apart.
    returns : str
        What it returns, in a few words (the README's table).
    builds_on : tuple of str
        The assignment functions its specification builds on, directly or
        through the ones it builds on. While it is graded the sandboxed child
        may call the reference of exactly these, and of nothing else
        (``autograder.reference.BUILDS_ON``; checked against the reference
        modules' imports by ``tests/grader/test_hostile_oracle.py``).
    bonus : bool
        True for a bonus function (notebook 08, nbgrader's second assignment
        ``bonus``): graded like the others, its points counted apart.
    """

    name: str
    notebook: str
    points: int
    returns: str
    builds_on: tuple[str, ...] = ()
    bonus: bool = False


FUNCTIONS = (
    AssignmentFunction("euler_angles_to_transform", "02-bones-and-euler-angles.ipynb", 8,
                       "(4,4)"),
    AssignmentFunction("forward_kinematics", "03-forward-kinematics.ipynb", 12,
                       "(m,4,4); bones in any order",
                       builds_on=("euler_angles_to_transform",)),
    AssignmentFunction("transformed_tips", "03-forward-kinematics.ipynb", 8,
                       "(3·len(b),) as `[x0 y0 z0 x1 …]`",
                       builds_on=("forward_kinematics", "euler_angles_to_transform")),
    AssignmentFunction("catmull_rom_interpolation", "04-keyframes.ipynb", 12,
                       "(3,); keyframes = list of `(t, xzx)`"),
    AssignmentFunction("linear_blend_skinning", "05-skinning.ipynb", 10,
                       "(n,3)"),
    AssignmentFunction("copy_skeleton_at", "06-ik-energy-and-jacobian.ipynb", 6,
                       "a new skeleton; the input is untouched"),
    AssignmentFunction("end_effectors_objective_and_gradient", "06-ik-energy-and-jacobian.ipynb", 10,
                       "`(f, grad_f, proj_z)`",
                       builds_on=("transformed_tips", "kinematics_jacobian", "copy_skeleton_at",
                                  "forward_kinematics", "euler_angles_to_transform")),
    AssignmentFunction("kinematics_jacobian", "06-ik-energy-and-jacobian.ipynb", 10,
                       "(3·len(b), 3m); forward differences, h = 1e-7 degrees",
                       builds_on=("transformed_tips", "copy_skeleton_at", "forward_kinematics",
                                  "euler_angles_to_transform")),
    AssignmentFunction("line_search", "07-ik-solver.ipynb", 12,
                       "σ"),
    AssignmentFunction("projected_gradient_descent", "07-ik-solver.ipynb", 12,
                       "z (a new array)",
                       builds_on=("line_search",)),
    AssignmentFunction("gauss_newton_step", "bonus/08-beyond-gradient-descent.ipynb", 4,
                       "dz, the least-norm minimiser of ‖J dz + r‖", bonus=True),
    AssignmentFunction("levenberg_marquardt_step", "bonus/08-beyond-gradient-descent.ipynb", 6,
                       "dz solving `(JᵀJ + λI) dz = −Jᵀr`", bonus=True),
)

BY_NAME = {function.name: function for function in FUNCTIONS}
ASSIGNMENT_TOTAL = 100   # what the assignment's (not the bonus) points add up to


def assignment_functions() -> tuple[AssignmentFunction, ...]:
    """The functions of the assignment proper, in order (no bonus)."""
    return tuple(function for function in FUNCTIONS if not function.bonus)


def bonus_functions() -> tuple[AssignmentFunction, ...]:
    """The bonus functions of notebook 08, in order."""
    return tuple(function for function in FUNCTIONS if function.bonus)


def check(functions=FUNCTIONS) -> None:
    """Raise ValueError if the table contradicts itself.

    Names are unique, the assignment's points add up to ``ASSIGNMENT_TOTAL``,
    and ``builds_on`` names only functions of the table, never the function
    itself.
    """
    names = [function.name for function in functions]
    if len(set(names)) != len(names):
        raise ValueError(f"kinlib/assignment/functions.py: a name is in FUNCTIONS twice: {names}")
    total = sum(function.points for function in functions if not function.bonus)
    if total != ASSIGNMENT_TOTAL:
        raise ValueError(f"kinlib/assignment/functions.py: the assignment's points add up to {total}, "
                         f"not {ASSIGNMENT_TOTAL}")
    for function in functions:
        unknown = [other for other in function.builds_on if other not in names or other == function.name]
        if unknown:
            raise ValueError(f"kinlib/assignment/functions.py: {function.name}'s builds_on names {unknown}, "
                             "not other functions of FUNCTIONS")


check()
