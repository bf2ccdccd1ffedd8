"""target: line_search. When no step lowers f it returns the last (tiny, non-descending) sigma, max_step / 2^65, instead of 0.0."""
FIND = """    return 0.0"""
REPLACE = """    return sigma"""
