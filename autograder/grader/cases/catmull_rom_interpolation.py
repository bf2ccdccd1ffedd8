"""Cases for catmull_rom_interpolation: interior, at keys, outside, few keys, errors.

``cases(rng)`` covers each branch of the spec (the docstring of
kinlib/assignment/catmull_rom_interpolation.py), the wrong branch most likely
next to it, and the case that tells the two apart. The robot arm's animations
loop (first key = last key), so the cases that decide between "the first key"
and "the last key" use ``UNEVEN``: five keys at uneven times from t_0 = -1
(not 0), whose first and last values differ in every angle and whose middle
keys are not on a line.
Design notes: docs/internals.md, section autograder/grader/cases/catmull_rom_interpolation.py.
"""
import numpy as np

from autograder import reference

from .common import Case, bundled, close_to, raises, scale_of

# The rule: autograder/grader/cases/common.py, "tolerances"; s is the largest angle
# returned. Angles up to a few hundred degrees through a cubic: rounding ~1e-13 s;
# 1e-9 s accepts any arrangement of the Hermite basis and fails wrong tangents.
RELATIVE_TOLERANCE = {"xzx": 1e-9}


def _label(index):
    return f"angle θ{int(index[0]) + 1}"


def _case(name, keyframes, t, note, visible=True):
    expected = reference.catmull_rom_interpolation(keyframes, t)
    return Case(id=f"catmull_rom_interpolation/{name}", function="catmull_rom_interpolation",
                args=(keyframes, float(t)), note=note, visible=visible,
                check=close_to(expected, RELATIVE_TOLERANCE["xzx"] * scale_of(expected), _label))


def _random_keys(rng, n):
    times = np.cumsum(rng.uniform(0.2, 2.0, size=n))
    return [(float(t), rng.uniform(-180, 180, size=3)) for t in times]


def cases(rng):
    arm = bundled("robot-arm")
    animated = [keys for keys in arm.fk_anim if len(keys) >= 4]
    many, few = max(animated, key=len), min(animated, key=len)
    t0, t_end = many[0][0], many[-1][0]
    result = [
        _case("robot-arm-between-keys", many, (2 * many[1][0] + many[2][0]) / 3, "inside a segment"),
        _case("robot-arm-at-a-key", many, many[2][0], "exactly at an interior key"),
        _case("robot-arm-first-segment", many, (many[0][0] + many[1][0]) / 2,
              "first segment: one-sided tangent at the first key"),
        _case("robot-arm-last-segment", many, 0.3 * many[-2][0] + 0.7 * t_end,
              "last segment: one-sided tangent at the last key"),
        _case("before-the-first-key", many, t0 - 1.5, "t before the first key holds it"),
        _case("after-the-last-key", many, t_end + 2.25, "t after the last key holds it (no wrapping)"),
        _case("at-the-last-key", few, few[-1][0], "exactly at the last key"),
        _case("one-key", [(1.0, np.array([10.0, -20.0, 30.0]))], 3.0, "one key: its value"),
        _case("two-keys-linear", [(0.0, np.zeros(3)), (2.0, np.array([30.0, 60.0, -90.0]))], 0.5,
              "two keys: a straight line"),
    ]
    times = np.array([0.0, 0.3, 1.4, 1.5, 3.2])
    linear = [(float(t), np.array([5.0, -3.0, 12.0]) * t + [1.0, 2.0, -4.0]) for t in times]
    result.append(_case("linear-motion-uneven-times", linear, 1.45,
                        "keys on a line in time, unevenly spaced: the line itself"))
    for k in range(3):
        keys = _random_keys(rng, int(rng.integers(4, 8)))
        t = rng.uniform(keys[0][0], keys[-1][0])
        result.append(_case(f"random-keys-{k}", keys, t, "random keys at uneven times", visible=False))
    result += _uneven_cases()
    result.append(Case(id="catmull_rom_interpolation/no-keys", function="catmull_rom_interpolation",
                       args=([], 0.0), check=raises("ValueError"), note="no keys: ValueError"))
    result.append(Case(id="catmull_rom_interpolation/times-not-increasing",
                       function="catmull_rom_interpolation",
                       args=([(0.0, np.zeros(3)), (2.0, np.ones(3)), (1.0, np.zeros(3))], 0.5),
                       check=raises("ValueError"), note="key times not increasing: ValueError"))
    result.append(Case(id="catmull_rom_interpolation/times-repeated",
                       function="catmull_rom_interpolation",
                       args=([(0.0, np.zeros(3)), (1.0, np.ones(3)), (1.0, np.full(3, 2.0)),
                              (2.0, np.zeros(3))], 0.5),
                       check=raises("ValueError"),
                       note="two keys at the same time (not strictly increasing): ValueError"))
    return result


# Five keys at uneven times, t_0 = -1 (not 0); first and last values differ in
# every angle, and no three consecutive keys lie on a line.
UNEVEN = [(-1.0, [10.0, -40.0, 25.0]), (0.2, [70.0, 20.0, -35.0]), (0.5, [-15.0, 95.0, 60.0]),
          (2.0, [40.0, -10.0, 5.0]), (2.7, [-60.0, 30.0, 150.0])]
THREE = [(0.5, [10.0, -40.0, 25.0]), (1.1, [70.0, 20.0, -35.0]), (3.0, [-15.0, 95.0, 60.0])]
JUST = 1e-3   # s: "just inside/outside" a key; a slope of ~100°/s moves ~0.1° (tolerance ~1e-7°)


def _keys(pairs):
    return [(float(t), np.array(p, dtype=float)) for t, p in pairs]


def _uneven_cases():
    uneven, three = _keys(UNEVEN), _keys(THREE)
    t0, t_last = uneven[0][0], uneven[-1][0]
    return [
        _case("uneven-first-segment", uneven, -0.4,
              "first segment, t_0 = -1: one-sided tangent at the first key, central at the second"),
        _case("uneven-interior-segment", uneven, 1.1,
              "a middle segment of uneven length: tangents divide by t_{i+1} - t_{i-1}"),
        _case("uneven-last-segment", uneven, 2.3, "last segment: one-sided tangent at the last key"),
        _case("at-the-first-key", uneven, t0, "exactly at t_0: the first key's value"),
        _case("just-after-the-first-key", uneven, t0 + JUST, "just inside the key range, at its start"),
        _case("just-before-the-first-key", uneven, t0 - JUST,
              "just before t_0: the first key's value (not extrapolated)"),
        _case("before-the-first-key-uneven", uneven, t0 - 4.0,
              "well before t_0: the first key's value, not the last's"),
        _case("at-the-last-key-uneven", uneven, t_last,
              "exactly at t_last: the last key's value (first and last differ here)"),
        _case("just-before-the-last-key", uneven, t_last - JUST, "just inside the key range, at its end"),
        _case("just-after-the-last-key", uneven, t_last + JUST,
              "just after t_last: the last key's value (not extrapolated, not wrapped)"),
        _case("long-after-the-last-key", uneven, t_last + 2.5 * (t_last - t0),
              "long after t_last: the last key's value (no looping: t % duration is the caller's)"),
        _case("three-keys-first-segment", three, 0.8, "three keys: first segment"),
        _case("three-keys-second-segment", three, 2.2, "three keys: second segment"),
        _case("three-keys-at-the-middle-key", three, 1.1, "three keys: exactly at the middle one"),
        _case("two-keys-offset", _keys([(0.25, [-30.0, 10.0, 80.0]), (1.75, [45.0, -50.0, 20.0])]), 1.3,
              "two keys from t = 0.25: a straight line between them"),
        _case("one-key-before-it", _keys([(1.0, [10.0, -20.0, 30.0])]), -2.0,
              "one key, t before it: its value"),
    ]
