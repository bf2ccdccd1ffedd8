"""``kinlib.serialize.decode`` for the child's side: what the grader sent, decoded faster.

``decode(value, make_callable=None)`` gives the same value as kinlib's
``decode`` (tests/grader/test_fast_decode.py compares them), but builds each
bone with ``Bone.trusted``, without ``Bone``'s checks and copies: those bones
were checked Bones in the grader. A bone whose JSON is not exactly what
``fast_encode.encode`` writes goes through ``Bone(**fields)``, and anything but
arrays, bones, lists, tuples, dicts and callables goes to kinlib's ``decode``.

Only the child uses it, on the grader's messages. The grader decodes what
the child sends with kinlib's ``decode``: there ``Bone.__post_init__``'s
checks are the boundary (``docs/security.md``).

Design notes: docs/internals.md, section autograder/grader/sandbox/fast_decode.py.
"""
import numpy as np
from numpy import array as _array  # bound now: a submission that patches np.array cannot break decoding

from kinlib.bone import Bone
from kinlib.serialize import BONE_FIELDS, _numeric_dtype
from kinlib.serialize import decode as kinlib_decode

_FLOAT64 = np.dtype("float64")
_DTYPES = {}   # dtype name -> numpy dtype, for the names kinlib's decode accepts


def _dtype(name):
    if type(name) is not str:
        return _numeric_dtype(name)   # its ValueError
    dtype = _DTYPES.get(name)
    if dtype is None:
        dtype = _DTYPES[name] = _numeric_dtype(name)   # ValueError for anything but plain numbers
    return dtype


def _float_array(value, shape: tuple):
    """The float64 array of ``shape`` that ``value`` encodes, or None if it is not exactly one."""
    if type(value) is not dict or value.get("dtype") != "float64" or "__ndarray__" not in value:
        return None
    array = _array(value["__ndarray__"], dtype=_FLOAT64)
    return array if array.shape == shape and value.get("shape") == list(shape) else None


def _bone(fields):
    if type(fields) is dict and len(fields) == len(BONE_FIELDS):
        parent_index, weight_index = fields.get("parent_index"), fields.get("weight_index")
        length = fields.get("length")
        if type(parent_index) is int and type(weight_index) is int and type(length) is float:
            rest_T = _float_array(fields.get("rest_T"), (4, 4))
            angles = [_float_array(fields.get(name), (3,)) for name in ("xzx", "xzx_min", "xzx_max")]
            if rest_T is not None and all(a is not None for a in angles):
                return Bone.trusted(parent_index, weight_index, rest_T, length, *angles)
    return kinlib_decode({"__bone__": fields})


def decode(value, make_callable=None):
    """The same value as ``kinlib.serialize.decode(value, make_callable)``."""
    kind = type(value)
    if kind is list:
        return [decode(v, make_callable) for v in value]
    if kind is not dict:
        return value
    if "__ndarray__" in value:
        array = _array(value["__ndarray__"], dtype=_dtype(value.get("dtype", "float64")))
        return array.reshape(value["shape"]) if "shape" in value else array
    if "__bone__" in value:
        return _bone(value["__bone__"])
    if "__tuple__" in value:
        return tuple(decode(v, make_callable) for v in value["__tuple__"])
    if "__dict__" in value:
        return {k: decode(v, make_callable) for k, v in value["__dict__"].items()}
    return kinlib_decode(value, make_callable)
