"""target: linear_blend_skinning. Multiplies row vectors by T instead of T transposed, V_h @ T[j], which applies T[j] transposed."""
FIND = """        moved = (np.asarray(T[j], dtype=float) @ V_h.T).T  # (n, 4)"""
REPLACE = """        moved = V_h @ np.asarray(T[j], dtype=float)  # (n, 4)"""
