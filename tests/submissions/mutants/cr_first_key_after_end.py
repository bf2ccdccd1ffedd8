"""target: catmull_rom_interpolation. Holds the first key instead of the last for t >= t_last (issue 18: on looping animations, whose first and last keys coincide, it looks right)."""
FIND = """    if t >= times[n - 1]:
        return points[n - 1].copy()"""
REPLACE = """    if t >= times[n - 1]:
        return points[0].copy()"""
