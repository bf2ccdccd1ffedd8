"""``sandbox.fast_decode.decode`` gives exactly kinlib's decoding, on everything the grader sends.

The child decodes the grader's messages with it (the cases' arguments, the
served references' answers): same types, same numbers, same dtypes and
shapes, writeable contiguous arrays as ``Bone.__post_init__``'s copies are. A
bone that is not exactly what ``fast_encode.encode`` writes goes through
``Bone(**fields)``, with its checks and errors.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from autograder.grader.sandbox.fast_decode import decode
from autograder.grader.sandbox.fast_encode import encode
from grading_values import every_case_value
from kinlib.bone import Bone
from kinlib.rig_error import RigError
from kinlib.serialize import decode as kinlib_decode


def _assert_same(fast, slow, where="value"):
    assert type(fast) is type(slow), where
    if isinstance(slow, np.ndarray):
        assert (fast.dtype, fast.shape) == (slow.dtype, slow.shape), where
        assert fast.tobytes() == slow.tobytes(), where
    elif isinstance(slow, Bone):
        for name in ("parent_index", "weight_index", "length", "rest_T", "xzx", "xzx_min", "xzx_max"):
            _assert_same(getattr(fast, name), getattr(slow, name), f"{where}.{name}")
            if name in ("rest_T", "xzx", "xzx_min", "xzx_max"):   # writeable and contiguous, as Bone's copies
                flags = getattr(fast, name).flags
                assert flags.writeable and flags.c_contiguous, where
    elif isinstance(slow, (list, tuple)):
        assert len(fast) == len(slow), where
        for k, (f, s) in enumerate(zip(fast, slow)):
            _assert_same(f, s, f"{where}[{k}]")
    elif isinstance(slow, dict):
        assert fast.keys() == slow.keys(), where
        for key in slow:
            _assert_same(fast[key], slow[key], f"{where}[{key!r}]")
    elif isinstance(slow, float) and np.isnan(slow):
        assert np.isnan(fast), where
    else:
        assert fast == slow, where


def _decodes_alike(value):
    """Through JSON as the child gets it, then both decoders."""
    wire = json.loads(json.dumps(encode(value, lambda f: "grader:1"), allow_nan=True))
    _assert_same(decode(wire, lambda key: key), kinlib_decode(wire, lambda key: key))


@pytest.mark.parametrize("value", [
    1, 1.5, float("nan"), True, None, "text", np.arange(6, dtype=np.int32).reshape(2, 3),
    np.eye(4), np.zeros(0), np.zeros((0, 3)), np.array([True, False]), (1, np.ones(2)),
    {"a": [np.ones(3), (2,)]}, print,
    Bone(parent_index=0, length=2.0, xzx=[1, 2, 3]), [Bone(), Bone(weight_index=1, xzx_max=[1, 2, np.inf])],
])
def test_each_kind_of_value_decodes_as_kinlib_decodes_it(value):
    _decodes_alike(value)


def test_every_case_and_every_reference_answer_decodes_as_kinlib_decodes_it():
    for value in every_case_value():
        _decodes_alike(value)


@pytest.mark.parametrize("fields", [
    {"parent_index": 1.5},                                  # not an integer: RigError
    {"parent_index": True, "length": 1.0},                  # a bool, not an int
    {"length": 2},                                          # an int length: float() of it
    {"rest_T": {"__ndarray__": list(range(16)), "dtype": "float64", "shape": [16]}},
    {"xzx": {"__ndarray__": [1, 2, 3], "dtype": "int64", "shape": [3]}},
    {"xzx": [1, 2, 3]},                                     # a plain list
    {"xzx": {"__ndarray__": [1, 2], "dtype": "float64", "shape": [2]}},   # ValueError
    {"extra": 1},
])
def test_a_bone_not_as_the_grader_encodes_one_is_built_and_checked_by_Bone(fields):
    full = encode(Bone(parent_index=0, length=1.0))["__bone__"]
    wire = {"__bone__": {**full, **fields}}
    try:
        slow = kinlib_decode(wire)
    except (RigError, ValueError) as error:
        with pytest.raises(type(error), match="."):
            decode(wire)
        return
    _assert_same(decode(wire), slow)


def test_a_forged_dtype_is_refused_as_kinlib_refuses_it():
    with pytest.raises(ValueError, match="only numbers cross"):
        decode({"__ndarray__": [1], "dtype": "S1000000000"})
