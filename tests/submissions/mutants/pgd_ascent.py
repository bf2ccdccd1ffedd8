"""target: projected_gradient_descent. Steps along +grad_f (dz = grad_f(z)): uphill, so the line search finds no step and it stops at once."""
FIND = """        dz = -np.array(grad_f(z), dtype=float)"""
REPLACE = """        dz = np.array(grad_f(z), dtype=float)"""
