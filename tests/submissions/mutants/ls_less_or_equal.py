"""target: line_search. Accepts a step when f(proj_z(z + sigma dz)) <= f(z), not only when it is strictly lower."""
FIND = """        if f(proj_z(z + sigma * dz)) < f0:"""
REPLACE = """        if f(proj_z(z + sigma * dz)) <= f0:"""
