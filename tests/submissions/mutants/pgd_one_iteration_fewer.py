"""target: projected_gradient_descent. Loops range(max_iters - 1): one iteration fewer than max_iters."""
FIND = """    for it in range(max_iters):"""
REPLACE = """    for it in range(max_iters - 1):"""
