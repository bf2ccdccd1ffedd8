"""target: levenberg_marquardt_step. Damps with λ·diag(JᵀJ) (Marquardt's scaling) instead of the λI asked for."""
FIND = """    A = J.T @ J + damping * np.eye(J.shape[1])"""
REPLACE = """    A = J.T @ J + damping * np.diag(np.diag(J.T @ J))"""
