"""Properties of kinlib.random_skeleton: what the reference's property tests
(tests/reference/test_*.py) rely on the generator for.
"""
import numpy as np
from hypothesis import given

from kinlib import validate_skeleton
from kinlib.random_skeleton import permute_bones, random_skeleton
from reference_oracles import limits_of, rest_tail, rest_tip
from strategies import QUICK, seeds, skeleton_cases


# ---------------------------------------------------------------------------
# The generator itself: the properties below rely on what it promises
# ---------------------------------------------------------------------------

@QUICK
@given(skeleton_cases(1, 10, detached_probability=0.0))
def test_random_skeleton_is_valid_with_every_tail_on_its_parents_tip(case):
    skeleton = case.skeleton
    k = sum(bone.weight_index >= 0 for bone in skeleton)
    validate_skeleton(skeleton, k)
    assert len(skeleton) == case.m
    assert any(bone.parent_index == -1 for bone in skeleton)
    assert sorted(b.weight_index for b in skeleton if b.weight_index >= 0) == list(range(k))
    for bone in skeleton:
        assert bone.length >= 0 and np.all(bone.xzx == 0)
        assert np.all(bone.xzx_min <= bone.xzx_max)
        if bone.parent_index != -1:
            np.testing.assert_array_equal(rest_tail(bone), rest_tip(skeleton[bone.parent_index]))


@QUICK
@given(skeleton_cases(1, 10))
def test_random_pose_lies_within_the_limits(case):
    A = case.pose()
    lower, upper = limits_of(case.skeleton)
    assert A.shape == (3 * case.m,)
    assert np.all((lower <= A) & (A <= upper))
    free = ~np.isfinite(lower) & ~np.isfinite(upper)
    assert np.all(np.abs(A[free]) <= 180)


@QUICK
@given(skeleton_cases(1, 10), seeds)
def test_permute_bones_keeps_every_bones_parent(case, seed):
    order = np.random.default_rng(seed).permutation(case.m)
    permuted = permute_bones(case.skeleton, order)
    for k, bone in enumerate(permuted):
        old = case.skeleton[order[k]]
        np.testing.assert_array_equal(bone.rest_T, old.rest_T)
        if old.parent_index == -1:
            assert bone.parent_index == -1
        else:
            assert order[bone.parent_index] == old.parent_index


def test_random_skeleton_shuffle_puts_some_parent_after_its_child():
    rng = np.random.default_rng(7)
    skeletons = [random_skeleton(rng, 10) for _ in range(10)]
    assert any(bone.parent_index > i for skeleton in skeletons
               for i, bone in enumerate(skeleton))
    in_order = random_skeleton(rng, 10, shuffle=False)
    assert all(bone.parent_index < i for i, bone in enumerate(in_order))
