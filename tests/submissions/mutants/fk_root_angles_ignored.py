"""target: forward_kinematics. Treats every root as fixed: T = identity for a root, whatever its own xzx."""
FIND = """            local = rest @ euler_angles_to_transform(bone.xzx) @ np.linalg.inv(rest)
            T[i] = parent_T @ local"""
REPLACE = """            if p == -1:
                T[i] = np.eye(4)
            else:
                local = rest @ euler_angles_to_transform(bone.xzx) @ np.linalg.inv(rest)
                T[i] = parent_T @ local"""
