"""target: line_search. Halves the step before the first test, so max_step itself is never tried (it starts at max_step / 2)."""
FIND = """        if f(proj_z(z + sigma * dz)) < f0:
            return sigma
        sigma = sigma / 2"""
REPLACE = """        sigma = sigma / 2
        if f(proj_z(z + sigma * dz)) < f0:
            return sigma"""
