"""Keyframe interpolation beyond Catmull-Rom, for the lecturer (it contains
the Catmull-Rom solution as a special case, so it stays on the TA side).

Conventions as ``catmull_rom_interpolation``: keys ``(t_i, p_i)`` at
strictly increasing times, tangents in units per second, cubic Hermite on
each segment with the tangents scaled by the segment's length ``h``, the
end keys held outside the key range.

Kochanek-Bartels (TCB)
----------------------
With the one-sided slopes ``s_l = (p_i - p_{i-1}) / Δl`` and
``s_r = (p_{i+1} - p_i) / Δr`` (``Δl = t_i - t_{i-1}``, ``Δr = t_{i+1} - t_i``),
the tangents leaving and entering key i are

    m_out = 2 (A Δl s_l + B Δr s_r) / (Δl + Δr),  A = (1-T)(1+B')(1+C)/2,  B = (1-T)(1-B')(1-C)/2
    m_in  = 2 (C' Δl s_l + D Δr s_r) / (Δl + Δr), C' = (1-T)(1+B')(1-C)/2, D = (1-T)(1-B')(1+C)/2

for tension T, bias B' and continuity C. At T = C = B' = 0 every
coefficient is 1/2 and both tangents are ``(p_{i+1} - p_{i-1}) / (t_{i+1} - t_{i-1})``:
Catmull-Rom exactly. At the first and last key the one-sided slope times
(1 - T) is used, as Catmull-Rom uses the one-sided slope.

Rotations by quaternions
------------------------
``slerp_rotation`` turns each key's Euler angles into a unit quaternion and
interpolates between neighbouring keys along the great circle (the shorter
way round), so a bone turns about one fixed axis at constant speed between
two keys, whatever the Euler angles do.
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
