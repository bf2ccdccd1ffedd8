"""target: catmull_rom_interpolation. Does not clamp at the ends: before t_0 and after t_last it evaluates the first or last segment's cubic at s < 0 or s > 1."""
FIND = """    if n == 1 or t <= times[0]:
        return points[0].copy()
    if t >= times[n - 1]:
        return points[n - 1].copy()

    # find the segment t_i <= t < t_{i+1}
    i = 0
    while not (times[i] <= t < times[i + 1]):
        i += 1"""
REPLACE = """    if n == 1:
        return points[0].copy()

    # find the segment t_i <= t < t_{i+1}
    if t < times[0]:
        i = 0
    elif t >= times[n - 1]:
        i = n - 2
    else:
        i = 0
        while not (times[i] <= t < times[i + 1]):
            i += 1"""
