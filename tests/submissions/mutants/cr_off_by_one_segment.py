"""target: catmull_rom_interpolation. Finds the segment with np.searchsorted(times, t) without the -1, so inside (t_{i-1}, t_i) it evaluates the next segment's cubic at s < 0 (right only in the last segment and at the keys)."""
FIND = """    i = 0
    while not (times[i] <= t < times[i + 1]):
        i += 1"""
REPLACE = """    i = min(int(np.searchsorted(times, t)), n - 2)"""
