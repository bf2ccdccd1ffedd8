"""target: catmull_rom_interpolation. Uses the uniform-time tangents m_i = (p_{i+1} - p_{i-1}) / 2 (and p_1 - p_0, p_last - p_{last-1} at the ends), ignoring the key times."""
FIND = """        if k == 0:
            return (points[1] - points[0]) / (times[1] - times[0])
        if k == n - 1:
            return (points[n - 1] - points[n - 2]) / (times[n - 1] - times[n - 2])
        return (points[k + 1] - points[k - 1]) / (times[k + 1] - times[k - 1])"""
REPLACE = """        if k == 0:
            return points[1] - points[0]
        if k == n - 1:
            return points[n - 1] - points[n - 2]
        return (points[k + 1] - points[k - 1]) / 2"""
