"""Properties of the reference line_search, on random skeletons.

Oracles, helpers and the derivation of tolerances: reference_oracles.py.
"""
import numpy as np
from hypothesis import assume, given, strategies as st

from autograder import reference
from kinlib.assignment.line_search import MAX_HALVINGS
from reference_oracles import Counting, ik_problem
from strategies import QUICK, SLOW, skeleton_cases


# ---------------------------------------------------------------------------
# line_search
# ---------------------------------------------------------------------------

def assert_line_search_result(f, proj_z, z, dz, max_step, sigma):
    """sigma is the first of max_step / 2^k, k = 0..64, that strictly lowers f, or 0."""
    assert isinstance(sigma, float)
    energy = f(z)
    candidates = [max_step / 2**k for k in range(MAX_HALVINGS + 1)]
    lowers = [f(proj_z(z + c * dz)) < energy for c in candidates]
    if sigma == 0:
        assert not any(lowers), "returned 0 though a step lowers f"
        return
    assert sigma in candidates, f"sigma = {sigma!r} is not max_step / 2^k, 0 <= k <= 64"
    k = candidates.index(sigma)
    assert lowers[k], "sigma does not strictly lower f"
    assert not any(lowers[:k]), "a longer step (e.g. 2*sigma) also strictly lowers f"


@SLOW
@given(skeleton_cases(1, 6), st.sampled_from(["downhill", "uphill", "random"]),
       st.floats(-3, 4))
def test_line_search_returns_the_first_halving_that_strictly_lowers_ik_energy(case, kind,
                                                                          log_step):
    f, grad_f, proj_z, z = ik_problem(case)
    g = grad_f(z)
    dz = {"downhill": -g, "uphill": g,
          "random": case.rng.standard_normal(z.size) * 10}[kind]
    z_before, dz_before = z.copy(), dz.copy()
    counted = Counting(f)
    sigma = reference.line_search(counted, proj_z, z, dz, 10.0**log_step)
    assert counted.calls <= MAX_HALVINGS + 2          # f(z) and at most 65 tries
    np.testing.assert_array_equal(z, z_before)
    np.testing.assert_array_equal(dz, dz_before)
    assert_line_search_result(f, proj_z, z, dz, 10.0**log_step, sigma)


@QUICK
@given(st.integers(1, 6).flatmap(lambda n: st.tuples(
    *[st.tuples(st.floats(-10, 10), st.floats(-10, 10), st.floats(0.1, 10))] * n)),
    st.floats(-3, 5))
def test_line_search_on_a_quadratic_stops_at_the_first_step_below_the_exact_bound(
        rows, log_step):
    z, c, d = (np.array(column) for column in zip(*rows))
    f = lambda x: float(np.sum(d * (x - c) ** 2))  # noqa: E731
    identity = lambda x: np.array(x, dtype=float)  # noqa: E731
    dz = -2 * d * (z - c)                          # steepest descent
    assume(np.max(np.abs(dz)) > 1e-6)
    max_step = 10.0**log_step
    sigma = reference.line_search(f, identity, z, dz, max_step)
    assert_line_search_result(f, identity, z, dz, max_step, sigma)
    # g = -dz, so f(z + σ dz) - f(z) = σ g·dz + σ² dz·D dz = σ (σ dz·D dz - |dz|²)
    # is < 0 exactly when 0 < σ < σ* = |dz|² / (dz·D dz).
    bound = np.sum(dz**2) / np.sum(d * dz**2)
    k = next((k for k in range(MAX_HALVINGS + 1) if max_step / 2**k < bound), None)
    assume(k is not None)
    assume(abs(max_step / 2**k - bound) > 1e-9 * bound)   # clear of rounding at the bound
    assume(abs(max_step / 2**k) * np.max(np.abs(dz)) > 1e-6 * (1 + np.max(np.abs(z))))
    assert sigma == max_step / 2**k


@QUICK
@given(st.lists(st.floats(-10, 10), min_size=1, max_size=6), st.floats(-3, 5))
def test_line_search_uphill_or_zero_direction_returns_zero(z, log_step):
    z = np.array(z)
    c = np.zeros_like(z)
    assume(np.any(z != c))
    f = lambda x: float(np.sum((x - c) ** 2))  # noqa: E731
    identity = lambda x: np.array(x, dtype=float)  # noqa: E731
    # f(z + σ g) = (1 + 2σ)² f(z) >= f(z) for every σ >= 0: no step lowers f
    assert reference.line_search(f, identity, z, 2 * (z - c), 10.0**log_step) == 0.0
    assert reference.line_search(f, identity, z, np.zeros_like(z), 10.0**log_step) == 0.0


@QUICK
@given(st.lists(st.tuples(st.floats(-1, 1), st.floats(-5, 5)), min_size=1, max_size=6),
       st.floats(-3, 5))
def test_line_search_with_a_box_projection_returns_the_first_strictly_lowering_step(
        rows, log_step):
    z, c = (np.array(column) for column in zip(*rows))
    f = lambda x: float(np.sum((x - c) ** 2))  # noqa: E731
    box = lambda x: np.clip(x, -1, 1)  # noqa: E731
    dz = -2 * (z - c)
    z_before, dz_before = z.copy(), dz.copy()
    sigma = reference.line_search(f, box, z, dz, 10.0**log_step)
    np.testing.assert_array_equal(z, z_before)
    np.testing.assert_array_equal(dz, dz_before)
    assert_line_search_result(f, box, z, dz, 10.0**log_step, sigma)


def test_line_search_tries_max_step_over_2_to_the_64_last_and_no_smaller():
    # f(σ) = (σ - c)² lowers f(0) = c² exactly for 0 < σ < 2c; all values are
    # powers of two or 3/4 of one, so everything below is exact.
    f = lambda x: float((x[0] - c) ** 2)  # noqa: E731
    identity = lambda x: np.array(x, dtype=float)  # noqa: E731
    c = 0.75 * 2.0**-64          # only the 65th try, σ = 2^-64, lowers f
    assert reference.line_search(f, identity, np.zeros(1), np.ones(1), 1.0) == 2.0**-64
    c = 0.75 * 2.0**-65          # only a 66th try would: there is none
    assert reference.line_search(f, identity, np.zeros(1), np.ones(1), 1.0) == 0.0


def test_line_search_judges_the_projected_point():
    # Unprojected, z + 10000 dz is far beyond the target; projected onto the box
    # it is the nearest feasible point, which lowers f: the first try succeeds.
    f = lambda x: float(np.sum((x - 5.0) ** 2))  # noqa: E731
    box = lambda x: np.clip(x, -1, 1)  # noqa: E731
    assert reference.line_search(f, box, np.zeros(2), np.ones(2), 10000.0) == 10000.0
