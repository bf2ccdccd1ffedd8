"""target: euler_angles_to_transform. Multiplies the factors in reading order, R = Rx(θ1) @ Rz(θ2) @ Rx(θ3), so θ3 is applied first instead of θ1."""
FIND = """    result[0:3, 0:3] = rot_x(t3).dot(rot_z(t2)).dot(rot_x(t1))"""
REPLACE = """    result[0:3, 0:3] = rot_x(t1).dot(rot_z(t2)).dot(rot_x(t3))"""
