"""target: gauss_newton_step. Solves the normal equations JᵀJ dz = -Jᵀr directly: singular for a wide or rank-deficient J."""
FIND = """    return np.linalg.lstsq(J, -r, rcond=None)[0]"""
REPLACE = """    return np.linalg.solve(J.T @ J, -J.T @ r)"""
