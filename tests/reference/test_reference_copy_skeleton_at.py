"""Properties of the reference copy_skeleton_at, on random skeletons.

Oracles, helpers and the derivation of tolerances: reference_oracles.py.
"""
import numpy as np
import pytest
from hypothesis import assume, given, strategies as st

from autograder import reference
from reference_oracles import posed, deep_copy, assert_same_skeleton
from strategies import QUICK, skeleton_cases


# ---------------------------------------------------------------------------
# copy_skeleton_at
# ---------------------------------------------------------------------------

ARRAY_FIELDS = ("rest_T", "xzx", "xzx_min", "xzx_max")


@QUICK
@given(skeleton_cases(1, 8), st.booleans())
def test_copy_skeleton_at_poses_new_bones_and_leaves_its_inputs_untouched(case, as_list):
    skeleton = posed(case.skeleton, case.pose())
    A = case.pose(within_limits=False)
    before, A_before = deep_copy(skeleton), A.copy()
    copy = reference.copy_skeleton_at(skeleton, A.tolist() if as_list else A)
    assert_same_skeleton(skeleton, before)
    np.testing.assert_array_equal(A, A_before)
    assert len(copy) == case.m
    for i, (new, old) in enumerate(zip(copy, skeleton)):
        assert new is not old
        np.testing.assert_array_equal(new.xzx, A[3 * i:3 * i + 3])
        assert new.parent_index == old.parent_index and new.weight_index == old.weight_index
        assert new.length == old.length
        for name in ("rest_T", "xzx_min", "xzx_max"):
            np.testing.assert_array_equal(getattr(new, name), getattr(old, name))


@QUICK
@given(skeleton_cases(1, 8))
def test_copy_skeleton_at_shares_no_array_with_its_inputs(case):
    A = case.pose()
    copy = reference.copy_skeleton_at(case.skeleton, A)
    inputs = [A] + [getattr(bone, name) for bone in case.skeleton for name in ARRAY_FIELDS]
    outputs = [getattr(bone, name) for bone in copy for name in ARRAY_FIELDS]
    for out in outputs:
        for array in inputs:
            assert not np.shares_memory(out, array)
    # and the new bones share none among themselves either
    for a in range(len(outputs)):
        for b in range(a + 1, len(outputs)):
            assert not np.shares_memory(outputs[a], outputs[b])


@QUICK
@given(skeleton_cases(1, 8), st.sampled_from([-3, -2, -1, 1, 2, 3, 4]))
def test_copy_skeleton_at_wrong_length_raises_value_error(case, wrong):
    size = max(0, 3 * case.m + wrong)
    assume(size != 3 * case.m)
    with pytest.raises(ValueError):
        reference.copy_skeleton_at(case.skeleton, np.zeros(size))
