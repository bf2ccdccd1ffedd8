"""Properties of the reference catmull_rom_interpolation, on random skeletons.

Oracles, helpers and the derivation of tolerances: reference_oracles.py.
"""
import numpy as np
import pytest
from hypothesis import assume, given, strategies as st

from autograder import reference
from reference_oracles import EPS
from strategies import QUICK, angle_triples, keyframe_lists


# ---------------------------------------------------------------------------
# catmull_rom_interpolation
# ---------------------------------------------------------------------------

def key_scale(keys):
    """Magnitude of the values and of h·m on the curve (for rounding bounds)."""
    values = np.array([p for _, p in keys])
    times = np.array([t for t, _ in keys])
    scale = np.max(np.abs(values)) + 1
    if len(keys) > 1:
        slopes = np.abs(np.diff(values, axis=0)) / np.diff(times)[:, None]
        scale += np.max(slopes) * (np.max(np.abs(times)) + np.max(np.diff(times)) + 1)
    return scale


def documented_tangent(keys, i):
    times = [t for t, _ in keys]
    values = [np.asarray(p, dtype=float) for _, p in keys]
    before, after = max(i - 1, 0), min(i + 1, len(keys) - 1)
    return (values[after] - values[before]) / (times[after] - times[before])


@QUICK
@given(keyframe_lists(1, 6))
def test_catmull_rom_passes_through_the_keys(keys):
    atol = 1e-12 * key_scale(keys)
    for t, p in keys:
        value = reference.catmull_rom_interpolation(keys, t)
        assert value.shape == (3,)
        np.testing.assert_allclose(value, p, rtol=0, atol=atol)


@QUICK
@given(keyframe_lists(3, 6))
def test_catmull_rom_is_c1_at_interior_keys_with_the_documented_tangent(keys):
    # On each segment the curve is a cubic in t, so the one-sided 4-point
    # stencils below are exact for it: no truncation error. Their rounding:
    # coefficients sum to 40/6 in magnitude, each value is off by at most
    # ~16 eps S (S = key_scale: 4 Hermite terms of size <= |p| or h|m|, and
    # t rounded to eps|t| moves the curve by <= |m| eps |t|), so the error is
    # <= 40/6 · 16 eps S / δ; we allow 10x that.
    f = lambda t: reference.catmull_rom_interpolation(keys, t)  # noqa: E731
    times = [t for t, _ in keys]
    S = key_scale(keys)
    for i in range(1, len(keys) - 1):
        t = times[i]
        delta = min(times[i] - times[i - 1], times[i + 1] - times[i]) / 4
        right = (-11 * f(t) + 18 * f(t + delta) - 9 * f(t + 2 * delta) + 2 * f(t + 3 * delta)) / (6 * delta)
        left = (11 * f(t) - 18 * f(t - delta) + 9 * f(t - 2 * delta) - 2 * f(t - 3 * delta)) / (6 * delta)
        atol = 10 * 40 / 6 * 16 * EPS * S / delta
        np.testing.assert_allclose(right, left, rtol=0, atol=2 * atol)
        np.testing.assert_allclose(right, documented_tangent(keys, i), rtol=0, atol=atol)


@QUICK
@given(keyframe_lists(2, 6), st.floats(0, 1))
def test_catmull_rom_matches_the_documented_hermite_formula(keys, fraction):
    i = min(int(fraction * (len(keys) - 1)), len(keys) - 2)
    (t0, p0), (t1, p1) = keys[i], keys[i + 1]
    h = t1 - t0
    t = t0 + (fraction * (len(keys) - 1) - i) * h
    assume(t0 <= t < t1)
    s = (t - t0) / h
    m0, m1 = documented_tangent(keys, i), documented_tangent(keys, i + 1)
    expected = ((2 * s**3 - 3 * s**2 + 1) * p0 + (s**3 - 2 * s**2 + s) * h * m0
                + (-2 * s**3 + 3 * s**2) * p1 + (s**3 - s**2) * h * m1)
    np.testing.assert_allclose(reference.catmull_rom_interpolation(keys, t), expected, rtol=0,
                               atol=1e-12 * key_scale(keys))


@QUICK
@given(keyframe_lists(2, 6), angle_triples, angle_triples, st.floats(-1, 1))
def test_catmull_rom_reproduces_a_linear_motion_exactly(keys, a, b, u):
    # non-uniform times from keyframe_lists, values on the line a + b t
    linear = [(t, a / 4 + b / 40 * t) for t, _ in keys]
    times = [t for t, _ in linear]
    t = times[0] + (u + 1) / 2 * (times[-1] - times[0])
    np.testing.assert_allclose(reference.catmull_rom_interpolation(linear, t), a / 4 + b / 40 * t,
                               rtol=0, atol=1e-12 * key_scale(linear))


@QUICK
@given(keyframe_lists(1, 6), st.floats(1e-9, 100))
def test_catmull_rom_clamps_outside_the_key_times(keys, beyond):
    first, last = keys[0], keys[-1]
    np.testing.assert_array_equal(reference.catmull_rom_interpolation(keys, first[0] - beyond), first[1])
    np.testing.assert_array_equal(reference.catmull_rom_interpolation(keys, last[0] + beyond), last[1])
    np.testing.assert_array_equal(reference.catmull_rom_interpolation(keys, last[0]), last[1])


@QUICK
@given(keyframe_lists(1, 1), st.floats(-100, 100))
def test_catmull_rom_one_key_returns_it(keys, t):
    np.testing.assert_array_equal(reference.catmull_rom_interpolation(keys, t), keys[0][1])


def test_catmull_rom_no_keys_raise_value_error():
    with pytest.raises(ValueError):
        reference.catmull_rom_interpolation([], 0.0)


@QUICK
@given(keyframe_lists(2, 6), st.data())
def test_catmull_rom_non_increasing_times_raise_value_error(keys, data):
    i = data.draw(st.integers(1, len(keys) - 1), label="broken key")
    equal = data.draw(st.booleans(), label="equal instead of decreasing")
    new_time = keys[i - 1][0] if equal else keys[i - 1][0] - data.draw(st.floats(0.01, 5))
    broken = list(keys)
    broken[i] = (new_time, keys[i][1])
    with pytest.raises(ValueError):
        reference.catmull_rom_interpolation(broken, keys[0][0] + 0.001)


@QUICK
@given(keyframe_lists(2, 2), st.floats(0, 1))
def test_catmull_rom_two_keys_interpolate_linearly(keys, s):
    (t0, p0), (t1, p1) = keys
    t = t0 + s * (t1 - t0)
    np.testing.assert_allclose(reference.catmull_rom_interpolation(keys, t),
                               p0 + (t - t0) / (t1 - t0) * (p1 - p0),
                               rtol=0, atol=1e-12 * key_scale(keys))


@QUICK
@given(keyframe_lists(1, 6), st.floats(-20, 30))
def test_catmull_rom_leaves_the_keyframes_unchanged(keys, t):
    before = [(k, p.copy()) for k, p in keys]
    reference.catmull_rom_interpolation(keys, t)
    for (k, p), (k0, p0) in zip(keys, before):
        assert k == k0
        np.testing.assert_array_equal(p, p0)
