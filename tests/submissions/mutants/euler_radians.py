"""target: euler_angles_to_transform. Passes the angles to cos/sin as they are, i.e. treats the degrees as radians."""
FIND = """    t1, t2, t3 = [math.radians(a) for a in angles]"""
REPLACE = """    t1, t2, t3 = angles"""
