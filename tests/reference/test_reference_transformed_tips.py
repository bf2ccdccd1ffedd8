"""Properties of the reference transformed_tips, on random skeletons.

Oracles, helpers and the derivation of tolerances: reference_oracles.py.
"""
import numpy as np
from hypothesis import given, strategies as st

from autograder import reference
from reference_oracles import posed, fk_by_definition, rest_tail, apply, depth, coordinate_scale
from strategies import QUICK, skeleton_cases


# ---------------------------------------------------------------------------
# transformed_tips
# ---------------------------------------------------------------------------

@QUICK
@given(skeleton_cases(1, 8), st.integers(0, 6))
def test_transformed_tips_has_shape_3k(case, k):
    tips = reference.transformed_tips(posed(case.skeleton, case.pose()), case.bones(k))
    assert isinstance(tips, np.ndarray) and tips.shape == (3 * k,)


@QUICK
@given(skeleton_cases(1, 8), st.integers(1, 6))
def test_transformed_tips_equals_T_b_rest_T_b_length_x(case, k):
    skeleton = posed(case.skeleton, case.pose(within_limits=False))
    b = case.bones(k)
    T = fk_by_definition(skeleton)
    expected = np.concatenate([(T[i] @ skeleton[i].rest_T @ [skeleton[i].length, 0, 0, 1])[:3]
                               for i in b])
    np.testing.assert_allclose(reference.transformed_tips(skeleton, b), expected, rtol=0,
                               atol=1e-12 * coordinate_scale(skeleton) * depth(skeleton))


@QUICK
@given(skeleton_cases(1, 8), st.integers(1, 6))
def test_transformed_tips_stacks_one_tip_per_entry_of_b_in_order(case, k):
    skeleton = posed(case.skeleton, case.pose())
    b = case.bones(k)
    tips = reference.transformed_tips(skeleton, b)
    for j, bone in enumerate(b):
        np.testing.assert_array_equal(tips[3 * j:3 * j + 3], reference.transformed_tips(skeleton, [bone]))
    np.testing.assert_array_equal(reference.transformed_tips(skeleton, b[::-1]),
                                  tips.reshape(-1, 3)[::-1].reshape(-1))


@QUICK
@given(skeleton_cases(1, 8))
def test_transformed_tips_repeated_indices_repeat_the_tip(case):
    skeleton = posed(case.skeleton, case.pose())
    i = int(case.rng.integers(case.m))
    tips = reference.transformed_tips(skeleton, [i, i, i])
    np.testing.assert_array_equal(tips[0:3], tips[3:6])
    np.testing.assert_array_equal(tips[0:3], tips[6:9])


@QUICK
@given(skeleton_cases(1, 8, zero_length_probability=0.5))
def test_transformed_tips_of_a_zero_length_bone_is_its_pose_tail(case):
    skeleton = posed(case.skeleton, case.pose())
    T = reference.forward_kinematics(skeleton)
    for i, bone in enumerate(skeleton):
        if bone.length == 0:
            np.testing.assert_allclose(reference.transformed_tips(skeleton, [i]),
                                       apply(T[i], rest_tail(bone)), rtol=0, atol=1e-12)
