"""target: catmull_rom_interpolation. Sets the tangents at the first and last keys to zero instead of the one-sided differences."""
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
        if k == 0 or k == n - 1:
            return np.zeros(3)
        return (points[k + 1] - points[k - 1]) / (times[k + 1] - times[k - 1])

    h = times[i + 1] - times[i]
    s = (t - times[i]) / h
    h00 = 2 * s ** 3 - 3 * s ** 2 + 1
    h10 = s ** 3 - 2 * s ** 2 + s
    h01 = -2 * s ** 3 + 3 * s ** 2
    h11 = s ** 3 - s ** 2
    return (h00 * points[i] + h10 * h * slope(i)
            + h01 * points[i + 1] + h11 * h * slope(i + 1))
