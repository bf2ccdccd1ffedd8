"""Properties of the reference end_effectors_objective_and_gradient, on random skeletons.

Oracles, helpers and the derivation of tolerances: reference_oracles.py.
"""
import math

import numpy as np
import pytest
from hypothesis import given, strategies as st

from autograder import reference
from kinlib.assignment.kinematics_jacobian import H as JACOBIAN_STEP
from reference_oracles import (EPS, DEG, posed, limits_of, fk_by_definition, rest_tip, apply,
                               deep_copy, assert_same_skeleton, coordinate_scale, tip_rounding,
                               reach, central_difference, effectors_and_targets, CENTRAL_STEP)
from strategies import QUICK, SLOW, skeleton_cases


# ---------------------------------------------------------------------------
# end_effectors_objective_and_gradient
# ---------------------------------------------------------------------------

@SLOW
@given(skeleton_cases(1, 8))
def test_objective_f_is_the_sum_of_squared_tip_distances(case):
    b, q = effectors_and_targets(case)
    f, _, _ = reference.end_effectors_objective_and_gradient(case.skeleton, b, q)
    for _ in range(3):
        A = case.pose(within_limits=False)
        skeleton = posed(case.skeleton, A)
        T = fk_by_definition(skeleton)
        expected = sum(np.sum((apply(T[i], rest_tip(skeleton[i])) - q[3 * j:3 * j + 3]) ** 2)
                       for j, i in enumerate(b))
        value = f(A)
        assert isinstance(value, float)
        assert value == pytest.approx(expected, rel=1e-12, abs=1e-12)


@SLOW
@given(skeleton_cases(1, 8))
def test_objective_ignores_the_bones_own_angles(case):
    b, q = effectors_and_targets(case)
    A = case.pose()
    at_rest = reference.end_effectors_objective_and_gradient(case.skeleton, b, q)
    elsewhere = reference.end_effectors_objective_and_gradient(
        posed(case.skeleton, case.pose(within_limits=False)), b, q)
    assert at_rest[0](A) == elsewhere[0](A)
    np.testing.assert_array_equal(at_rest[1](A), elsewhere[1](A))


@SLOW
@given(skeleton_cases(1, 6))
def test_objective_grad_f_agrees_with_central_differences_of_f(case):
    b, q = effectors_and_targets(case)
    f, grad_f, _ = reference.end_effectors_objective_and_gradient(case.skeleton, b, q)
    A = case.pose()
    skeleton = posed(case.skeleton, A)
    gradient = grad_f(A)
    assert gradient.shape == (3 * case.m,)
    central = central_difference(f, A, CENTRAL_STEP)
    # Tolerance. With residuals r_j = x_j - q_j and derivatives of x bounded
    # as above (|x^(i)| <= c^i rr, c = π/180, rr = reach):
    #   * reference: 2 J^T r with J off by <= eps_J per entry
    #     (jacobian_error_bound without the central part) and r off by delta
    #     per coordinate: error <= 2 sqrt(3k) (eps_J |r| + delta c rr);
    #   * central difference of f: truncation <= h²/6 max|f'''| with
    #     f''' = 2 Σ (3 x'·x'' + r·x''') <= 2 Σ (3 c³ rr² + |r_j| c³ rr);
    #     rounding <= δf / h with δf <= Σ (2 |r_j| sqrt(3) delta + 3 delta²) + 3k eps f.
    k = len(b)
    T = fk_by_definition(skeleton)
    residuals = np.array([apply(T[i], rest_tip(skeleton[i])) - q[3 * j:3 * j + 3]
                          for j, i in enumerate(b)])
    r_norms = np.linalg.norm(residuals, axis=1)
    rr = reach(skeleton, b)
    delta = tip_rounding(skeleton, max(coordinate_scale(skeleton), np.max(np.abs(q))))
    h = CENTRAL_STEP
    eps_J = JACOBIAN_STEP / 2 * DEG**2 * rr + 2 * delta / JACOBIAN_STEP
    reference_error = 2 * math.sqrt(3 * k) * (eps_J * np.linalg.norm(r_norms) + delta * DEG * rr)
    f3 = 2 * np.sum(3 * DEG**3 * rr**2 + r_norms * DEG**3 * rr)
    df = np.sum(2 * r_norms * math.sqrt(3) * delta + 3 * delta**2) + 3 * k * EPS * f(A)
    tolerance = reference_error + h**2 / 6 * f3 + df / h
    np.testing.assert_allclose(gradient, central.reshape(-1), rtol=0, atol=tolerance)


@QUICK
@given(skeleton_cases(1, 8), st.floats(0, 400))
def test_objective_proj_z_clamps_into_the_limits_and_is_idempotent(case, spread):
    b, q = effectors_and_targets(case)
    _, _, proj_z = reference.end_effectors_objective_and_gradient(case.skeleton, b, q)
    lower, upper = limits_of(case.skeleton)
    A = case.rng.uniform(-spread, spread, size=3 * case.m)
    A_before = A.copy()
    P = proj_z(A)
    np.testing.assert_array_equal(A, A_before)                  # input untouched
    assert P is not A and not np.shares_memory(P, A)            # a new array
    assert np.all((lower <= P) & (P <= upper))                  # inside the limits
    np.testing.assert_array_equal(proj_z(P), P)                 # idempotent
    np.testing.assert_array_equal(P, np.minimum(np.maximum(A, lower), upper))  # entrywise clamp


@QUICK
@given(skeleton_cases(1, 8))
def test_objective_proj_z_is_the_identity_on_feasible_points(case):
    b, q = effectors_and_targets(case)
    _, _, proj_z = reference.end_effectors_objective_and_gradient(case.skeleton, b, q)
    A = case.pose()  # within the limits, some angles exactly on them
    np.testing.assert_array_equal(proj_z(A), A)


@SLOW
@given(skeleton_cases(1, 6))
def test_objective_functions_leave_the_skeleton_unchanged(case):
    skeleton = posed(case.skeleton, case.pose())
    before = deep_copy(skeleton)
    b, q = effectors_and_targets(case)
    q_before = q.copy()
    f, grad_f, proj_z = reference.end_effectors_objective_and_gradient(skeleton, b, q)
    A = case.pose()
    f(A), grad_f(A), proj_z(A)
    assert_same_skeleton(skeleton, before)
    np.testing.assert_array_equal(q, q_before)
