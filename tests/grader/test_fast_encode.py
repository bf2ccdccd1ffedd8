"""``sandbox.fast_encode.encode`` gives exactly kinlib's encoding, on everything that crosses."""
from __future__ import annotations

import collections
import enum
import json

import numpy as np
import pytest

from autograder.grader.sandbox.fast_encode import encode
from grading_values import every_case_value
from kinlib.bone import Bone
from kinlib.serialize import encode as kinlib_encode


def _same(value):
    keys_fast, keys_kinlib = [], []
    fast = encode(value, lambda f: keys_fast.append(f) or f"k{len(keys_fast)}")
    slow = kinlib_encode(value, lambda f: keys_kinlib.append(f) or f"k{len(keys_kinlib)}")
    assert json.dumps(fast, allow_nan=True) == json.dumps(slow, allow_nan=True)
    assert keys_fast == keys_kinlib


class _Colour(enum.IntEnum):
    RED = 1


class _Sub(np.ndarray):
    pass


Pair = collections.namedtuple("Pair", "a b")


@pytest.mark.parametrize("value", [
    1, 1.5, float("nan"), True, None, "text", _Colour.RED, np.float32(2.5), np.int64(3),
    np.arange(6, dtype=np.int32).reshape(2, 3), np.eye(4), np.zeros(0), np.array([True, False]),
    np.array(["a"]), np.array([1 + 2j]), np.arange(3).view(_Sub), np.float64(1.0),
    [np.eye(2), (1, 2.0)], Pair(1, np.ones(2)), {"a": np.ones(2)}, {1: 2}, object(), print,
    Bone(parent_index=0, length=2.0, xzx=[1, 2, 3]), [Bone(), Bone(weight_index=1)],
])
def test_each_kind_of_value_encodes_as_kinlib_encodes_it(value):
    _same(value)


def test_every_case_and_every_reference_answer_encodes_as_kinlib_encodes_it():
    for value in every_case_value():
        _same(value)
