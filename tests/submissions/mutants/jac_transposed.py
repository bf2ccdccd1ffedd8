"""target: kinematics_jacobian. Returns the transpose, shape (3m, 3k): one row per angle instead of one column."""
FIND = """    return J"""
REPLACE = """    return J.T"""
