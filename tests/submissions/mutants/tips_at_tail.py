"""target: transformed_tips. Ignores the length: transforms the tail, T_b @ rest_T_b @ [0, 0, 0, 1]."""
FIND = """        tip = np.array([bone.length, 0.0, 0.0, 1.0])"""
REPLACE = """        tip = np.array([0.0, 0.0, 0.0, 1.0])"""
