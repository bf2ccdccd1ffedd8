"""target: catmull_rom_interpolation. Leaves out the factor h on the tangent terms: (s³-2s²+s) m_i instead of (s³-2s²+s) h m_i (right only when segments last one second)."""
import numpy as np


def catmull_rom_interpolation(keyframes, t):
    n = len(keyframes)
    if n == 0:
        raise ValueError("catmull_rom_interpolation: no keyframes")
    times = [float(key[0]) for key in keyframes]
    points = [np.array(key[1], dtype=float).reshape(3) for key in keyframes]
    for i in range(n - 1):
        if not times[i] < times[i + 1]:
            raise ValueError("catmull_rom_interpolation: times must increase strictly")
    if n == 1 or t <= times[0]:
        return points[0].copy()
    if t >= times[n - 1]:
        return points[n - 1].copy()
    i = 0
    while not (times[i] <= t < times[i + 1]):
        i += 1

    def slope(k):
        if k == 0:
            return (points[1] - points[0]) / (times[1] - times[0])
        if k == n - 1:
            return (points[n - 1] - points[n - 2]) / (times[n - 1] - times[n - 2])
        return (points[k + 1] - points[k - 1]) / (times[k + 1] - times[k - 1])

    h = times[i + 1] - times[i]
    s = (t - times[i]) / h
    h00 = 2 * s ** 3 - 3 * s ** 2 + 1
    h10 = s ** 3 - 2 * s ** 2 + s
    h01 = -2 * s ** 3 + 3 * s ** 2
    h11 = s ** 3 - s ** 2
    return (h00 * points[i] + h10 * slope(i)
            + h01 * points[i + 1] + h11 * slope(i + 1))
