"""target: projected_gradient_descent. Updates z = z + sigma dz without proj_z, so z leaves the joint limits."""
FIND = """        z = proj_z(z + sigma * dz)"""
REPLACE = """        z = z + sigma * dz"""
