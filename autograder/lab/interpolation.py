"""Keyframe interpolation beyond Catmull-Rom, for the lecturer (it contains
the Catmull-Rom solution as a special case, so it stays on the TA side).

Conventions as ``catmull_rom_interpolation``: keys ``(t_i, p_i)`` at strictly
increasing times, cubic Hermite on each segment, the end keys held outside.
``linear_interpolation``, ``kochanek_bartels(keyframes, t, tension,
continuity, bias)`` (TCB; all zero is Catmull-Rom exactly) and
``slerp_rotation`` (each key's Euler angles as a unit quaternion, turned along
the great circle: one fixed axis at constant speed between two keys).
Design notes (the TCB formulas): docs/internals.md, section autograder/lab/interpolation.py.
"""
from __future__ import annotations

import numpy as np

from kinlib.quaternions import matrix_from_quaternion, quaternion_from_matrix, slerp

from .. import reference


def _keys(keyframes):
    if len(keyframes) == 0:
        raise ValueError("no keyframes")
    times = np.array([t for t, _ in keyframes], dtype=float)
    values = np.array([np.asarray(p, dtype=float).reshape(3) for _, p in keyframes])
    if np.any(np.diff(times) <= 0):
        raise ValueError(f"key times must be strictly increasing, got {times.tolist()}")
    return times, values


def _segment(times, t):
    i = int(np.searchsorted(times, t, side="right") - 1)
    h = times[i + 1] - times[i]
    return i, h, (t - times[i]) / h


def _hermite(p0, m0, p1, m1, h, s):
    return ((2 * s**3 - 3 * s**2 + 1) * p0 + (s**3 - 2 * s**2 + s) * h * m0
            + (-2 * s**3 + 3 * s**2) * p1 + (s**3 - s**2) * h * m1)


def linear_interpolation(keyframes, t) -> np.ndarray:
    """Straight lines between keys; end keys held outside."""
    times, values = _keys(keyframes)
    if t <= times[0] or len(times) == 1:
        return values[0].copy()
    if t >= times[-1]:
        return values[-1].copy()
    i, _, s = _segment(times, t)
    return (1 - s) * values[i] + s * values[i + 1]


def kochanek_bartels(keyframes, t, tension=0.0, continuity=0.0, bias=0.0) -> np.ndarray:
    """TCB spline through the keys (see the module docstring); (3,) angles."""
    times, values = _keys(keyframes)
    if t <= times[0] or len(times) == 1:
        return values[0].copy()
    if t >= times[-1]:
        return values[-1].copy()
    n = len(times)

    def tangents(k):
        """(incoming, outgoing) tangent at key k, per second."""
        if k == 0 or k == n - 1:
            j = 1 if k == 0 else n - 1
            slope = (values[j] - values[j - 1]) / (times[j] - times[j - 1])
            return (1 - tension) * slope, (1 - tension) * slope
        dl, dr = times[k] - times[k - 1], times[k + 1] - times[k]
        sl, sr = (values[k] - values[k - 1]) / dl, (values[k + 1] - values[k]) / dr
        shared = (1 - tension) / 2
        a = shared * (1 + bias) * (1 + continuity)
        b = shared * (1 - bias) * (1 - continuity)
        c = shared * (1 + bias) * (1 - continuity)
        d = shared * (1 - bias) * (1 + continuity)
        scale = 2 / (dl + dr)
        return scale * (c * dl * sl + d * dr * sr), scale * (a * dl * sl + b * dr * sr)

    i, h, s = _segment(times, t)
    return _hermite(values[i], tangents(i)[1], values[i + 1], tangents(i + 1)[0], h, s)


def slerp_rotation(keyframes, t) -> np.ndarray:
    """A bone's rotation at time t, interpolated between key rotations by slerp; (4, 4)."""
    times, values = _keys(keyframes)
    quaternions = [quaternion_from_matrix(reference.euler_angles_to_transform(p)) for p in values]
    if t <= times[0] or len(times) == 1:
        return matrix_from_quaternion(quaternions[0])
    if t >= times[-1]:
        return matrix_from_quaternion(quaternions[-1])
    i, _, s = _segment(times, t)
    return matrix_from_quaternion(slerp(quaternions[i], quaternions[i + 1], s))
