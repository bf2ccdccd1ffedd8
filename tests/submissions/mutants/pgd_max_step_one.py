"""target: projected_gradient_descent. Starts each line search at max_step = 1 instead of 10000."""
FIND = """        sigma = line_search(f, proj_z, z, dz, FIRST_STEP)"""
REPLACE = """        sigma = line_search(f, proj_z, z, dz, 1.0)"""
