"""target: gauss_newton_step. Solves J dz = r: the step goes uphill."""
FIND = """    return np.linalg.lstsq(J, -r, rcond=None)[0]"""
REPLACE = """    return np.linalg.lstsq(J, r, rcond=None)[0]"""
