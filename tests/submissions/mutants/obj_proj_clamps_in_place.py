"""target: end_effectors_objective_and_gradient. proj_z clamps A in place (np.clip(A, low, high, out=A)) and returns A itself, changing the caller's array."""
FIND = """        A = np.array(A, dtype=float)
        return np.minimum(np.maximum(A, low), high)"""
REPLACE = """        np.clip(A, low, high, out=A)
        return A"""
