"""target: catmull_rom_interpolation. Leaves out the factor h on the tangent terms: (s³-2s²+s) m_i instead of (s³-2s²+s) h m_i (right only when segments last one second)."""
FIND = """    return (h00 * points[i] + h10 * h * slope(i)
            + h01 * points[i + 1] + h11 * h * slope(i + 1))"""
REPLACE = """    return (h00 * points[i] + h10 * slope(i)
            + h01 * points[i + 1] + h11 * slope(i + 1))"""
