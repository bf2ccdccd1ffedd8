"""target: catmull_rom_interpolation. The Hermite basis in matrix form, [s^3 s^2 s 1] @ M @ [p_i, p_{i+1}, h m_i, h m_{i+1}], the segment found by np.searchsorted and all tangents computed at once with array slices."""
import numpy as np


def catmull_rom_interpolation(keyframes, t):
    hermite = np.array([[2.0, -2.0, 1.0, 1.0],
                        [-3.0, 3.0, -2.0, -1.0],
                        [0.0, 0.0, 1.0, 0.0],
                        [1.0, 0.0, 0.0, 0.0]])
    if not keyframes:
        raise ValueError("catmull_rom_interpolation: no keyframes")
    times = np.array([float(key[0]) for key in keyframes])
    points = np.array([np.asarray(key[1], dtype=float).reshape(3) for key in keyframes])
    if np.any(times[1:] <= times[:-1]):
        raise ValueError("catmull_rom_interpolation: times must increase strictly")
    if t <= times[0]:
        return points[0].copy()
    if t >= times[-1]:
        return points[-1].copy()
    n = len(times)
    tangents = np.empty_like(points)
    tangents[0] = (points[1] - points[0]) / (times[1] - times[0])
    tangents[-1] = (points[-1] - points[-2]) / (times[-1] - times[-2])
    tangents[1:-1] = (points[2:] - points[:-2]) / (times[2:] - times[:-2])[:, None]
    i = int(np.searchsorted(times, t, side="right")) - 1
    i = min(max(i, 0), n - 2)
    h = times[i + 1] - times[i]
    s = (t - times[i]) / h
    G = np.stack([points[i], points[i + 1], h * tangents[i], h * tangents[i + 1]])
    return np.array([s ** 3, s ** 2, s, 1.0]) @ hermite @ G
