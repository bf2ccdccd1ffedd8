"""target: line_search. Tests f(z + sigma dz) without proj_z, so steps that only look good outside the limits are accepted, and good projected steps are missed."""
FIND = """        if f(proj_z(z + sigma * dz)) < f0:"""
REPLACE = """        if f(z + sigma * dz) < f0:"""
