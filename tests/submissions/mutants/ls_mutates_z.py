"""target: line_search. Steps with an in-place update (trial = z; trial += sigma dz), which moves the caller's z, so later trials start from the moved point."""
FIND = """        if f(proj_z(z + sigma * dz)) < f0:"""
REPLACE = """        trial = z
        trial += sigma * dz
        if f(proj_z(trial)) < f0:"""
