"""target: copy_skeleton_at. Never checks len(A) == 3m: extra angles are silently ignored instead of raising ValueError."""
FIND = """    A = np.array(A, dtype=float).flatten()
    if len(A) != 3 * len(skeleton):
        raise ValueError(f"copy_skeleton_at: expected {3 * len(skeleton)} angles, got {len(A)}")"""
REPLACE = """    A = np.array(A, dtype=float).flatten()"""
