"""``kinlib.serialize.encode``, faster for what served calls send most: arrays and Bones.

While a Jacobian or gradient case is graded, the child calls the grader's
``transformed_tips`` or ``forward_kinematics`` hundreds of times, and each
call's skeleton and answer are encoded: tens of thousands of small arrays per
submission. ``kinlib.serialize.encode`` spends most of that time in
``str(array.dtype)``, which numpy builds anew each time. ``encode`` here gives
exactly the same JSON value (``tests/grader/test_fast_encode.py`` compares the two on
every case's arguments and the references' answers), with the dtype names
looked up once per dtype and Bones' fields read directly; anything else goes
to kinlib's own ``encode``.
"""
import numpy as np

from kinlib.bone import Bone
from kinlib.serialize import BONE_FIELDS
from kinlib.serialize import encode as kinlib_encode

_DTYPE_NAMES = {}   # numpy dtype -> its str(), for the number kinds only


def _dtype_name(dtype) -> str | None:
    """``str(dtype)`` for a dtype of kind b, i, u or f, else None (kinlib's encode says what it is)."""
    name = _DTYPE_NAMES.get(dtype)
    if name is None and dtype.kind in "biuf":
        name = _DTYPE_NAMES[dtype] = str(dtype)
    return name


def encode(value, register_callable=None):
    """The same JSON-ready value as ``kinlib.serialize.encode(value, register_callable)``."""
    kind = type(value)
    if kind is float or kind is int or kind is str or kind is bool or value is None:
        return value
    if kind is np.ndarray:
        name = _dtype_name(value.dtype)
        if name is not None:
            return {"__ndarray__": value.tolist(), "dtype": name, "shape": list(value.shape)}
    elif kind is Bone:
        return {"__bone__": {name: encode(getattr(value, name), register_callable)
                             for name in BONE_FIELDS}}
    elif kind is list:
        return [encode(v, register_callable) for v in value]
    elif kind is tuple:
        return {"__tuple__": [encode(v, register_callable) for v in value]}
    return kinlib_encode(value, register_callable)
