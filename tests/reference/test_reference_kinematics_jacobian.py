"""Properties of the reference kinematics_jacobian, on random skeletons.

Oracles, helpers and the derivation of tolerances: reference_oracles.py.
"""
import numpy as np
from hypothesis import given, strategies as st

from autograder import reference
from reference_oracles import (DEG, posed, angles_of, ancestors, deep_copy, assert_same_skeleton,
                               coordinate_scale, tip_rounding, reach, jacobian_error_bound,
                               central_difference, CENTRAL_STEP)
from strategies import SLOW, skeleton_cases


# ---------------------------------------------------------------------------
# kinematics_jacobian
# ---------------------------------------------------------------------------

@SLOW
@given(skeleton_cases(1, 6), st.integers(1, 3))
def test_kinematics_jacobian_has_shape_3k_by_3m(case, k):
    J = reference.kinematics_jacobian(posed(case.skeleton, case.pose()), case.bones(k))
    assert J.shape == (3 * k, 3 * case.m)


@SLOW
@given(skeleton_cases(1, 6), st.integers(1, 3))
def test_kinematics_jacobian_agrees_with_central_differences(case, k):
    skeleton = posed(case.skeleton, case.pose())
    b = case.bones(k)
    a = angles_of(skeleton)
    J = reference.kinematics_jacobian(skeleton, b)
    central = central_difference(lambda A: reference.transformed_tips(posed(skeleton, A), b), a,
                                 CENTRAL_STEP)
    delta = tip_rounding(skeleton, coordinate_scale(skeleton))
    r = reach(skeleton, b)
    tolerance = jacobian_error_bound(r, delta, CENTRAL_STEP)
    np.testing.assert_allclose(J, central, rtol=0, atol=tolerance)
    # The check has teeth: entries are up to (π/180)·reach, and the tolerance
    # is a small fraction of that (a Jacobian per radian is off by 57x).
    # (A tiny reach, e.g. a lone zero-length bone, has only tiny entries.)
    assert tolerance < 1e-3 * DEG * max(r, 1.0)


@SLOW
@given(skeleton_cases(1, 6), st.integers(1, 3))
def test_kinematics_jacobian_columns_of_non_ancestors_are_zero(case, k):
    skeleton = posed(case.skeleton, case.pose())
    b = case.bones(k)
    J = reference.kinematics_jacobian(skeleton, b)
    for row, effector in enumerate(b):
        above = ancestors(skeleton, effector)
        for j in range(case.m):
            if j not in above:
                np.testing.assert_array_equal(J[3 * row:3 * row + 3, 3 * j:3 * j + 3], 0)


@SLOW
@given(skeleton_cases(1, 6))
def test_kinematics_jacobian_leaves_the_skeleton_unchanged(case):
    skeleton = posed(case.skeleton, case.pose())
    before = deep_copy(skeleton)
    reference.kinematics_jacobian(skeleton, case.bones(2))
    assert_same_skeleton(skeleton, before)
