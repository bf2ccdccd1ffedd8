"""target: catmull_rom_interpolation. Sets the tangents at the first and last keys to zero instead of the one-sided differences."""
FIND = """        if k == 0:
            return (points[1] - points[0]) / (times[1] - times[0])
        if k == n - 1:
            return (points[n - 1] - points[n - 2]) / (times[n - 1] - times[n - 2])"""
REPLACE = """        if k == 0 or k == n - 1:
            return np.zeros(3)"""
