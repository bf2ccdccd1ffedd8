"""The reference solutions of the assignment functions, one module each.

Their specifications are the docstrings of the student stubs in
``kinlib.assignment`` (copied onto these functions, so ``help`` shows them).
Which functions there are is read from ``kinlib.assignment.functions``; the
bonus steps of notebook 08 (gauss_newton_step, levenberg_marquardt_step) are
here too, not in ``__all__``; ``autograder.lab.solvers`` uses them. This
package never goes to students.
"""
import importlib

from kinlib.assignment.functions import FUNCTIONS

# Each reference, imported from its own file: ``reference.forward_kinematics`` and so on.
for _function in FUNCTIONS:
    globals()[_function.name] = getattr(importlib.import_module(f"{__name__}.{_function.name}"),
                                        _function.name)
del _function

__all__ = [function.name for function in FUNCTIONS if not function.bonus]   # the bonus steps are not listed


# What each function's specification builds on (``builds_on`` in
# kinlib/assignment/functions.py): while a function is graded the child may call the
# reference of exactly these. One that builds on the graded function would answer for it
# (``transformed_tips`` would grade ``forward_kinematics``); any other call runs the
# student's own. Checked against the imports by ``tests/grader/test_hostile_oracle.py``.
BUILDS_ON = {function.name: function.builds_on for function in FUNCTIONS}


def served_while_grading(name: str) -> dict:
    """``{function name: reference}`` the child may call while ``name`` is graded (``BUILDS_ON``).

    ``kinematics_jacobian`` is served as ``_served_jacobian.kinematics_jacobian``:
    the reference's numbers bit for bit, without recomputing the bones a
    perturbed angle does not move.
    """
    import sys

    from ._served_jacobian import kinematics_jacobian as served_jacobian
    module = sys.modules[__name__]
    served = {other: getattr(module, other) for other in BUILDS_ON[name]}
    if "kinematics_jacobian" in served:
        served["kinematics_jacobian"] = served_jacobian
    return served
