import numpy as np

from kinlib.assignment import catmull_rom_interpolation as _stub

from ._spec import specified_by


@specified_by(_stub)
def catmull_rom_interpolation(keyframes, t):
    if len(keyframes) == 0:
        raise ValueError("catmull_rom_interpolation: keyframes is empty")
    times = np.array([key[0] for key in keyframes], dtype=float)
    values = np.array([np.asarray(key[1], dtype=float).reshape(3) for key in keyframes])
    if np.any(np.diff(times) <= 0):
        raise ValueError("catmull_rom_interpolation: key times must be strictly "
                         f"increasing, got {times.tolist()}")
    if t <= times[0]:
        return values[0].copy()
    if t >= times[-1]:
        return values[-1].copy()

    def tangent(k):  # central difference inside, one-sided at the two ends
        before, after = max(k - 1, 0), min(k + 1, len(times) - 1)
        return (values[after] - values[before]) / (times[after] - times[before])

    i = np.searchsorted(times, t, side="right") - 1  # times[i] <= t < times[i+1]
    h = times[i + 1] - times[i]
    s = (t - times[i]) / h
    return ((2 * s**3 - 3 * s**2 + 1) * values[i]
            + (s**3 - 2 * s**2 + s) * h * tangent(i)
            + (-2 * s**3 + 3 * s**2) * values[i + 1]
            + (s**3 - s**2) * h * tangent(i + 1))
