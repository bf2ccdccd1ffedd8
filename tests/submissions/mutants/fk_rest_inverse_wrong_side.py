"""target: forward_kinematics. Conjugates the other way round: T_i = T_p @ inv(rest_T_i) @ E(xzx_i) @ rest_T_i."""
FIND = """            local = rest @ euler_angles_to_transform(bone.xzx) @ np.linalg.inv(rest)"""
REPLACE = """            local = np.linalg.inv(rest) @ euler_angles_to_transform(bone.xzx) @ rest"""
