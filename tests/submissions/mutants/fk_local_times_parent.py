"""target: forward_kinematics. Composes in the wrong order, T_i = (rest_T_i @ E(xzx_i) @ inv(rest_T_i)) @ T_p (the parent's motion applied first)."""
FIND = """            T[i] = parent_T @ local"""
REPLACE = """            T[i] = local @ parent_T"""
