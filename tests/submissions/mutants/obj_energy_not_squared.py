"""target: end_effectors_objective_and_gradient. The energy is the distance ||x - q|| (a square root) instead of the squared distance."""
FIND = """        return float(np.sum((x - targets) ** 2))"""
REPLACE = """        return float(np.linalg.norm(x - targets))"""
