"""target: transformed_tips. Returns the tips as a (k, 3) array, one row per bone, instead of the flat (3k,) vector."""
FIND = """    return out"""
REPLACE = """    return out.reshape(-1, 3)"""
