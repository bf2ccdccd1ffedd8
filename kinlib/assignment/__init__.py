"""The assignment functions: specifications and stubs.

Each function lives in its own file, named after it; its docstring is its
full specification, shared word for word with the reference solution the
grader holds. The bodies raise NotImplementedError naming the notebook in
which a student writes them.

Which functions there are, in which order, in which notebook and for how many
points is written once, in ``functions.FUNCTIONS``; the names below are read
from there. The bonus functions (notebook 08) come after the assignment's:
graded by the same grader, their points are counted apart from the
assignment's 100.
"""
import importlib

from .functions import FUNCTIONS, assignment_functions, bonus_functions

# In the order a student meets them.
FUNCTION_NAMES = tuple(function.name for function in assignment_functions())
# The bonus exercises of notebooks/bonus/08-beyond-gradient-descent.ipynb.
BONUS_FUNCTION_NAMES = tuple(function.name for function in bonus_functions())
ALL_FUNCTION_NAMES = tuple(function.name for function in FUNCTIONS)

# Each stub, imported from its own file: ``kinlib.assignment.forward_kinematics`` and so on.
for _name in ALL_FUNCTION_NAMES:
    globals()[_name] = getattr(importlib.import_module(f"{__name__}.{_name}"), _name)
del _name

__all__ = [*ALL_FUNCTION_NAMES, "FUNCTION_NAMES", "BONUS_FUNCTION_NAMES", "ALL_FUNCTION_NAMES"]
