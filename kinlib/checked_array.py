"""checked_array: what a function returned, as a finite float array of a known shape.

The one check of a returned array, shared by the grader's cases
(``autograder/grader/cases/common.py``), the workbook's visible checks
(``kinlib/checks.py``) and the views (``kinlib/views``), so that a wrong
shape, a non-number or a NaN is told the same way everywhere.
"""
from __future__ import annotations

import numpy as np

from .serialize import Unencodable


def checked_array(value, shape, what="the result"):
    """``value`` as a float array of ``shape`` with finite entries, else why not.

    Parameters
    ----------
    value : object
        What a function returned (in the grader: decoded from the sandbox; an
        ``Unencodable`` stands for what the child could not send).
    shape : tuple of int
        The shape it must have; ``()`` for a number.
    what : str
        How the message names it, e.g. ``"the result"``, ``"f at point 2"``,
        ``"the result of forward_kinematics"``.

    Returns
    -------
    (ndarray, None) or (None, str)
        The array, or None and a message that starts with ``what``:
        ``"the result has shape (4, 4), expected (24, 4, 4)"``.
    """
    shape = tuple(shape)
    if isinstance(value, Unencodable):
        return None, f"{what} is {value!r}; expected an array of shape {shape}"
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None, f"{what} is not numeric ({type(value).__name__}); expected shape {shape}"
    if array.shape != shape:
        return None, f"{what} has shape {array.shape}, expected {shape}"
    if not np.all(np.isfinite(array)):
        return None, f"{what} contains NaN or infinity"
    return array, None
