"""target: linear_blend_skinning. Loops over the weight columns and takes the first bone using each: a second bone sharing a column is left out."""
FIND = """    for j in range(len(skeleton)):
        column = skeleton[j].weight_index
        if column < 0:
            continue"""
REPLACE = """    for column in range(W.shape[1]):
        owners = [k for k in range(len(skeleton)) if skeleton[k].weight_index == column]
        if not owners:
            continue
        j = owners[0]"""
