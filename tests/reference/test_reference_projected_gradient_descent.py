"""Properties of the reference projected_gradient_descent, on random skeletons.

Oracles, helpers and the derivation of tolerances: reference_oracles.py.
"""
import numpy as np
import pytest
from hypothesis import assume, given, strategies as st

from autograder import reference
from reference_oracles import posed, limits_of, ancestors, Counting, ik_problem
from strategies import QUICK, SLOW, SkeletonCase, skeleton_cases


# ---------------------------------------------------------------------------
# projected_gradient_descent
# ---------------------------------------------------------------------------

@SLOW
@given(skeleton_cases(1, 5), st.integers(1, 4))
def test_pgd_never_raises_ik_energy_and_never_leaves_the_limits(case, iterations):
    f, grad_f, proj_z, z = ik_problem(case)
    lower, upper = limits_of(case.skeleton)
    z_before = z.copy()
    energies = [f(z)]
    current = z
    for _ in range(iterations):
        current = reference.projected_gradient_descent(f, grad_f, proj_z, 1, current)
        energies.append(f(current))
        assert np.all((lower <= current) & (current <= upper))
    assert all(after <= before for before, after in zip(energies, energies[1:]))
    np.testing.assert_array_equal(z, z_before)
    # iterations compose: n iterations at once equal n single iterations
    np.testing.assert_array_equal(
        reference.projected_gradient_descent(f, grad_f, proj_z, iterations, z), current)


@SLOW
@given(skeleton_cases(1, 5))
def test_pgd_returns_a_new_array_and_leaves_z_untouched(case):
    f, grad_f, proj_z, z = ik_problem(case)
    z_before = z.copy()
    for iterations in (0, 1):
        out = reference.projected_gradient_descent(f, grad_f, proj_z, iterations, z)
        assert isinstance(out, np.ndarray) and out.shape == z.shape
        assert out is not z and not np.shares_memory(out, z)
        np.testing.assert_array_equal(z, z_before)
    np.testing.assert_array_equal(reference.projected_gradient_descent(f, grad_f, proj_z, 0, z), z)


def test_pgd_max_iters_zero_returns_z_unchanged():
    z = np.array([1.0, -2.0, 3.0])
    grad_f = Counting(lambda x: 2 * x)
    out = reference.projected_gradient_descent(lambda x: float(x @ x), grad_f, np.array, 0, z)
    np.testing.assert_array_equal(out, z)
    assert grad_f.calls == 0


@QUICK
@given(st.lists(st.tuples(st.floats(-10, 10), st.floats(-10, 10)), min_size=1, max_size=5),
       st.integers(1, 6))
def test_pgd_on_a_quadratic_follows_the_closed_form(rows, iterations):
    # f = |z - c|², dz = -2(z - c): f(z + σ dz) < f(z) iff σ < 1, so the line
    # search from 10000 settles on 10000 / 2^14 = 0.6103515625 every time and
    # z - c shrinks by the factor 1 - 2σ = -0.220703125 per iteration.
    z, c = (np.array(column) for column in zip(*rows))
    assume(np.max(np.abs(z - c)) > 1e-3)
    f = lambda x: float(np.sum((x - c) ** 2))  # noqa: E731
    grad_f = Counting(lambda x: 2 * (x - c))
    out = reference.projected_gradient_descent(f, grad_f, lambda x: np.array(x), iterations, z)
    expected = c + (1 - 2 * 10000 / 2**14) ** iterations * (z - c)
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12 * (1 + np.max(np.abs(z - c))))
    assert grad_f.calls == iterations       # no early stop while f still falls


@QUICK
@given(st.lists(st.tuples(st.floats(-1, 1), st.floats(-5, 5)), min_size=1, max_size=5),
       st.integers(1, 6))
def test_pgd_with_a_box_projection_never_raises_f_nor_leaves_the_box(rows, iterations):
    z, c = (np.array(column) for column in zip(*rows))
    f = lambda x: float(np.sum((x - c) ** 2))  # noqa: E731
    out = reference.projected_gradient_descent(f, lambda x: 2 * (x - c),
                                       lambda x: np.clip(x, -1, 1), iterations, z)
    assert f(out) <= f(z)
    assert np.all(np.abs(out) <= 1)


def test_pgd_stops_on_a_zero_gradient_or_a_zero_step():
    z = np.array([0.5, -0.25])
    grad_f = Counting(lambda x: np.zeros_like(x))
    out = reference.projected_gradient_descent(lambda x: float(x @ x), grad_f, np.array, 50, z)
    np.testing.assert_array_equal(out, z)
    assert grad_f.calls == 1
    # f flat: no step strictly lowers it, sigma = 0, nothing can change any more
    grad_f = Counting(lambda x: np.ones_like(x))
    out = reference.projected_gradient_descent(lambda x: 1.0, grad_f, np.array, 50, z)
    np.testing.assert_array_equal(out, z)
    assert grad_f.calls == 1


SMALL_CHAIN = dict(limits=False, root_probability=0.0, chain_probability=1.0,
                   zero_length_probability=0.0, length_range=(0.7, 1.4))


@pytest.mark.parametrize("seed", range(8))
def test_pgd_converges_on_a_reachable_target_for_a_small_chain(seed):
    # Fixed seeds, not Hypothesis: how fast this step rule converges depends
    # on the case. The line search takes the LONGEST halving of 10000 that
    # lowers f at all (no sufficient-decrease condition), which may sit just
    # below 2/λ_max of the Hessian; the stiffest direction then flips sign
    # each iteration and shrinks only slowly (seen: E falling by 0.5% per
    # iteration at E ~ 1e-5, for a chain whose J is conditioned to 2.5).
    # So "converges within N iterations" is a property of particular cases.
    case = SkeletonCase(seed, 2 + seed % 2, SMALL_CHAIN)
    skeleton = case.skeleton
    tip_bone = max(range(case.m), key=lambda i: len(ancestors(skeleton, i)))
    # A target pose where the chain is well conditioned (J's singular values
    # within a factor 4), away from the straight-arm singularity.
    for _ in range(100):
        target_pose = case.pose()
        sv = np.linalg.svd(reference.kinematics_jacobian(posed(skeleton, target_pose), [tip_bone]),
                           compute_uv=False)
        if sv[0] < 4 * sv[2]:
            break
    target = reference.transformed_tips(posed(skeleton, target_pose), [tip_bone])
    f, grad_f, proj_z = reference.end_effectors_objective_and_gradient(skeleton, [tip_bone], target)
    start = target_pose + case.rng.uniform(-10, 10, size=3 * case.m)
    out = reference.projected_gradient_descent(f, grad_f, proj_z, 400, start)
    assert f(out) < 1e-10, f"E = {f(out):.3g} after 400 iterations (from {f(start):.3g})"
