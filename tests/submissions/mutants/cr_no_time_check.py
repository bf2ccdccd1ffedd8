"""target: catmull_rom_interpolation. Never checks that the key times increase strictly, so repeated or decreasing times give a value instead of ValueError."""
FIND = """        points.append(np.array(key[1], dtype=float).reshape(3))
    for i in range(n - 1):
        if not times[i] < times[i + 1]:
            raise ValueError("catmull_rom_interpolation: times must increase strictly")"""
REPLACE = """        points.append(np.array(key[1], dtype=float).reshape(3))"""
