"""target: projected_gradient_descent. Uses a fixed step sigma = 0.1 instead of line_search."""
FIND = """        sigma = line_search(f, proj_z, z, dz, FIRST_STEP)"""
REPLACE = """        sigma = 0.1"""
