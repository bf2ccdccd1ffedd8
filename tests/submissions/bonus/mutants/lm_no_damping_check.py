"""target: levenberg_marquardt_step. Accepts damping 0 (and then fails on a singular matrix only sometimes)."""
FIND = """    if not (np.isfinite(damping) and damping > 0):"""
REPLACE = """    if not np.isfinite(damping):"""
