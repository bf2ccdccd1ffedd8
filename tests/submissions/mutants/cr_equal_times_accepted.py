"""target: catmull_rom_interpolation. Rejects only decreasing key times: two keys at the same time pass the check (the spec asks for strictly increasing times)."""
FIND = """        if not times[i] < times[i + 1]:"""
REPLACE = """        if times[i] > times[i + 1]:"""
