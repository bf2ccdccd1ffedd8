"""target: linear_blend_skinning. Does not skip bones with weight_index -1, so W[:, -1] (the last column) weighs their (possibly NaN) transforms."""
PATCHES = [
    ("""        column = skeleton[j].weight_index
        if column < 0:
            continue""",
     """        column = skeleton[j].weight_index"""),
    ("""        U = U + W[:, column:column + 1] * moved[:, :3]""",
     """        U = U + W[:, [column]] * moved[:, :3]"""),
]
