"""target: line_search. Tries sigma * dz instead of z + sigma * dz: right only when z is zero, as it is in most of the toy cases."""
FIND = """        if f(proj_z(z + sigma * dz)) < f0:"""
REPLACE = """        if f(proj_z(sigma * dz)) < f0:"""
