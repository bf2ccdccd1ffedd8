"""Cases for catmull_rom_interpolation: interior, at keys, outside, few keys, errors."""
import numpy as np

from autograder import reference as R

from .common import Case, bundled, close_to, raises, scale_of

POINTS = 12
# Angles up to a few hundred degrees through a cubic: rounding ~1e-13 s;
# 1e-9 s accepts any arrangement of the Hermite basis and fails wrong tangents.
RELATIVE_TOLERANCE = 1e-9


def _label(index):
    return f"angle θ{int(index[0]) + 1}"


def _case(name, keyframes, t, note, visible=True):
    expected = R.catmull_rom_interpolation(keyframes, t)
    return Case(id=f"catmull_rom_interpolation/{name}", function="catmull_rom_interpolation",
                args=(keyframes, float(t)), note=note, visible=visible,
                check=close_to(expected, RELATIVE_TOLERANCE * scale_of(expected), _label))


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
    result.append(Case(id="catmull_rom_interpolation/no-keys", function="catmull_rom_interpolation",
                       args=([], 0.0), check=raises("ValueError"), note="no keys: ValueError"))
    result.append(Case(id="catmull_rom_interpolation/times-not-increasing",
                       function="catmull_rom_interpolation",
                       args=([(0.0, np.zeros(3)), (2.0, np.ones(3)), (1.0, np.zeros(3))], 0.5),
                       check=raises("ValueError"), note="key times not increasing: ValueError"))
    return result
