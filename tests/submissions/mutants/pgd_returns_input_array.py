"""target: projected_gradient_descent. Never copies z: with 0 iterations, or when it stops at once, it returns the caller's array itself instead of a new one."""
FIND = """    z = np.array(z, dtype=float)  # a copy: the caller's z stays as it is
    for it in range(max_iters):"""
REPLACE = """    for it in range(max_iters):"""
