"""target: end_effectors_objective_and_gradient. The gradient is J^T (x - q), without the factor 2 of d/dA ||x - q||²."""
FIND = """        return 2.0 * (J.T @ (x - targets))"""
REPLACE = """        return J.T @ (x - targets)"""
