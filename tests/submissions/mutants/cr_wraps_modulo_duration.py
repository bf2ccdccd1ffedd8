"""target: catmull_rom_interpolation. Loops instead of clamping: a t outside [t_0, t_last) is wrapped to t_0 + (t - t_0) % (t_last - t_0), so t_last itself gives p_0."""
FIND = """    if n == 1 or t <= times[0]:
        return points[0].copy()
    if t >= times[n - 1]:
        return points[n - 1].copy()"""
REPLACE = """    if n == 1:
        return points[0].copy()
    if t < times[0] or t >= times[n - 1]:
        t = times[0] + (t - times[0]) % (times[n - 1] - times[0])"""
