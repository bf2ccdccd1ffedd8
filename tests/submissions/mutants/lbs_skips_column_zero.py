"""target: linear_blend_skinning. Tests `if bone.weight_index:` for "has weights", which also skips the bone whose column is 0."""
FIND = """        if column < 0:"""
REPLACE = """        if not column:"""
