"""target: end_effectors_objective_and_gradient. proj_z returns a copy of A without clamping it to the limits."""
FIND = """        return np.minimum(np.maximum(A, low), high)"""
REPLACE = """        return A"""
