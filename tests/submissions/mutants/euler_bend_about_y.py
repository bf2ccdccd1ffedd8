"""target: euler_angles_to_transform. Bends about the y-axis (Ry(θ2)) instead of the z-axis."""
PATCHES = [
    ("""    def rot_z(a):
        R = np.eye(3)
        R[0, 0] = math.cos(a)
        R[0, 1] = -math.sin(a)
        R[1, 0] = math.sin(a)
        R[1, 1] = math.cos(a)
        return R""",
     """    def rot_y(a):
        R = np.eye(3)
        R[0, 0] = math.cos(a)
        R[0, 2] = math.sin(a)
        R[2, 0] = -math.sin(a)
        R[2, 2] = math.cos(a)
        return R"""),
    ("""    result[0:3, 0:3] = rot_x(t3).dot(rot_z(t2)).dot(rot_x(t1))""",
     """    result[0:3, 0:3] = rot_x(t3).dot(rot_y(t2)).dot(rot_x(t1))"""),
]
