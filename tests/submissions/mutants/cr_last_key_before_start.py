"""target: catmull_rom_interpolation. Holds the last key instead of the first for t <= t_0 (the mirror of issue 18; a looping animation hides it)."""
FIND = """    if n == 1 or t <= times[0]:
        return points[0].copy()"""
REPLACE = """    if n == 1 or t <= times[0]:
        return points[n - 1].copy()"""
