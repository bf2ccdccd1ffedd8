"""target: linear_blend_skinning. Uses the bone's position j in the list as its column of W instead of weight_index (and skips nobody)."""
FIND = """        column = skeleton[j].weight_index
        if column < 0:
            continue"""
REPLACE = """        column = j"""
