"""target: transformed_tips. Forgets rest_T: T_b @ [length_b, 0, 0, 1], the tip of the canonical bone."""
FIND = """        moved = T[indices[k]] @ (bone.rest_T @ tip)"""
REPLACE = """        moved = T[indices[k]] @ tip"""
