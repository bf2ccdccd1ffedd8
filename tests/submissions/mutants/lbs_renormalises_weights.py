"""target: linear_blend_skinning. Divides each vertex's result by the sum of its weights, i.e. renormalises W per row."""
PATCHES = [
    ("""    U = np.zeros((n, 3))""",
     """    U = np.zeros((n, 3))
    total = np.zeros((n, 1))"""),
    ("""        U = U + W[:, column:column + 1] * moved[:, :3]""",
     """        U = U + W[:, column:column + 1] * moved[:, :3]
        total = total + W[:, column:column + 1]"""),
    ("""    return U""",
     """    return U / np.where(total == 0, 1.0, total)"""),
]
