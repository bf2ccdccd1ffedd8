"""target: forward_kinematics. Leaves out inv(rest_T): T_i = T_p @ rest_T_i @ E(xzx_i), so even the rest pose is not the identity."""
FIND = """            local = rest @ euler_angles_to_transform(bone.xzx) @ np.linalg.inv(rest)"""
REPLACE = """            local = rest @ euler_angles_to_transform(bone.xzx)"""
