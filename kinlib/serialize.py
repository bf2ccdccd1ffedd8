"""JSON encoding of kinlib values: arrays, Bones, tuples, callables by reference.

Values cross as JSON with a few tagged forms:

* ndarray -> ``{"__ndarray__": nested lists, "dtype": "float64", "shape": [...]}``
* Bone    -> ``{"__bone__": {field: value, ...}}``
* tuple   -> ``{"__tuple__": [...]}``; a dict -> ``{"__dict__": {...}}``
* a callable -> ``{"__callable__": key}``, where the sender chooses the key
  (an id the receiver can call back, or a description it can rebuild)

NaN and infinities are allowed (Python's JSON dialect). Anything else that
is not plain JSON (an object, a generator, ...) is sent as
``{"__unencodable__": type name}`` so that the receiver can say what was
wrong. Nothing is ever pickled. The grader's sandbox speaks this encoding
(autograder/grader/sandbox/protocol.py), and so do the workbook's own checks.
"""
import numpy as np
from numpy import array as _array  # bound now: a submission that patches np.array cannot break decoding

from .bone import Bone

BONE_FIELDS = ("parent_index", "weight_index", "rest_T", "length", "xzx", "xzx_min", "xzx_max")


def encode(value, register_callable=None):
    """A JSON-ready copy of ``value`` (see the module docstring)."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "biuf":
            return {"__unencodable__": f"ndarray of dtype {value.dtype}"}
        return {"__ndarray__": value.tolist(), "dtype": str(value.dtype), "shape": list(value.shape)}
    if isinstance(value, (bool, int, str)) or value is None:
        return value
    if isinstance(value, float):
        return value
    if isinstance(value, np.generic) and value.dtype.kind in "biuf":
        return value.item()
    if isinstance(value, Bone):
        return {"__bone__": {name: encode(getattr(value, name), register_callable)
                             for name in BONE_FIELDS}}
    if isinstance(value, tuple):
        return {"__tuple__": [encode(v, register_callable) for v in value]}
    if isinstance(value, list):
        return [encode(v, register_callable) for v in value]
    if isinstance(value, dict) and all(isinstance(k, str) for k in value):
        return {"__dict__": {k: encode(v, register_callable) for k, v in value.items()}}
    if callable(value) and register_callable is not None:
        return {"__callable__": register_callable(value)}
    return {"__unencodable__": type(value).__name__}


def _numeric_dtype(name):
    """The dtype named ``name`` if it is a plain number type, else ValueError.

    The name is whatever the sender wrote: a forged ``"S1000000000"`` would
    make the receiver allocate 1 GB per entry. encode() only ever sends
    b, i, u, f kinds, so nothing legitimate is refused.
    """
    try:
        dtype = np.dtype(name) if isinstance(name, str) else None
    except TypeError:   # not a dtype at all
        dtype = None
    if dtype is None or dtype.kind not in "biuf" or dtype.itemsize > 16:
        raise ValueError(f"an array of dtype {str(name)[:40]!r}: only numbers cross")
    return dtype


def decode(value, make_callable=None):
    """Inverse of :func:`encode`; callables become ``make_callable(id)``."""
    if isinstance(value, list):
        return [decode(v, make_callable) for v in value]
    if not isinstance(value, dict):
        return value
    if "__ndarray__" in value:
        array = _array(value["__ndarray__"], dtype=_numeric_dtype(value.get("dtype", "float64")))
        return array.reshape(value["shape"]) if "shape" in value else array
    if "__bone__" in value:
        fields = {k: decode(v) for k, v in value["__bone__"].items() if k in BONE_FIELDS}
        return Bone(**fields)
    if "__tuple__" in value:
        return tuple(decode(v, make_callable) for v in value["__tuple__"])
    if "__dict__" in value:
        return {k: decode(v, make_callable) for k, v in value["__dict__"].items()}
    if "__callable__" in value:
        if make_callable is None:
            raise ValueError("a callable arrived where none was expected")
        return make_callable(value["__callable__"])
    if "__unencodable__" in value:
        return Unencodable(value["__unencodable__"])
    raise ValueError(f"unknown tagged value with keys {sorted(value)[:5]}")


class Unencodable:
    """Stands for a value the other side could not send (its type name)."""

    def __init__(self, type_name):
        self.type_name = str(type_name)[:100]

    def __repr__(self):
        return f"<a {self.type_name}, which the grader cannot read>"


def arrays_in(value):
    """Every ndarray inside ``value``: in lists, tuples, dict values and bones
    (anything with ``rest_T`` and ``xzx``, so bone-like objects count too)."""
    if isinstance(value, np.ndarray):
        yield value
    elif isinstance(value, (list, tuple)):
        for item in value:
            yield from arrays_in(item)
    elif isinstance(value, dict):
        for item in value.values():
            yield from arrays_in(item)
    elif hasattr(value, "rest_T") and hasattr(value, "xzx"):
        for name in ("rest_T", "xzx", "xzx_min", "xzx_max"):
            yield from arrays_in(getattr(value, name, None))
