"""target: copy_skeleton_at. Gives each copied bone a view A[3i:3i+3] of the caller's A as its xzx (no .copy()), so the copy and A share memory."""
PATCHES = [
    ("""    A = np.array(A, dtype=float).flatten()""",
     """    A = np.asarray(A, dtype=float).reshape(-1)"""),
    ("""                                 xzx_max=bone.xzx_max.copy()))""",
     """                                 xzx_max=bone.xzx_max.copy()))
        new_skeleton[-1].xzx = A[3 * i:3 * i + 3]"""),
]
