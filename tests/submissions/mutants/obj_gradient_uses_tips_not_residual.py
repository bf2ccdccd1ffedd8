"""target: end_effectors_objective_and_gradient. The gradient is 2 J^T x: the tips themselves instead of the residual x - q."""
FIND = """        return 2.0 * (J.T @ (x - targets))"""
REPLACE = """        return 2.0 * (J.T @ x)"""
