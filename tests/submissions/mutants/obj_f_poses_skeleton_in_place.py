"""target: end_effectors_objective_and_gradient. f and grad_f pose the caller's skeleton in place (bone.xzx = A[3i:3i+3]) instead of posing a copy."""
PATCHES = [
    ("""    skeleton = copy_skeleton_at(skeleton, np.zeros(3 * len(skeleton)))  # my own copy
    b = np.asarray(b, dtype=int).reshape(-1)""",
     """    b = np.asarray(b, dtype=int).reshape(-1)"""),
    ("""    def f(A):
        x = transformed_tips(copy_skeleton_at(skeleton, A), b)""",
     """    def pose(A):
        A = np.asarray(A, dtype=float)
        for i, bone in enumerate(skeleton):
            bone.xzx = A[3 * i:3 * i + 3].copy()
        return skeleton

    def f(A):
        x = transformed_tips(pose(A), b)"""),
    ("""        posed = copy_skeleton_at(skeleton, A)""",
     """        posed = pose(A)"""),
]
