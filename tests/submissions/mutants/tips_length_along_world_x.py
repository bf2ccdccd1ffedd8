"""target: transformed_tips. Puts the rest tip at rest tail + (length, 0, 0) in world coordinates instead of along the bone (rest_T @ [length, 0, 0, 1])."""
FIND = """        tip = np.array([bone.length, 0.0, 0.0, 1.0])
        moved = T[indices[k]] @ (bone.rest_T @ tip)"""
REPLACE = """        tip = np.append(bone.rest_T[:3, 3] + np.array([bone.length, 0.0, 0.0]), 1.0)
        moved = T[indices[k]] @ tip"""
