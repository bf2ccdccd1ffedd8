"""target: transformed_tips. Stacks the tips with np.concatenate, which raises for an empty b instead of returning an empty vector."""
FIND = """    out = np.zeros(3 * len(indices))
    for k in range(len(indices)):
        bone = skeleton[indices[k]]
        tip = np.array([bone.length, 0.0, 0.0, 1.0])
        moved = T[indices[k]] @ (bone.rest_T @ tip)
        out[3 * k:3 * k + 3] = moved[:3]"""
REPLACE = """    tips = []
    for k in range(len(indices)):
        bone = skeleton[indices[k]]
        tip = np.array([bone.length, 0.0, 0.0, 1.0])
        moved = T[indices[k]] @ (bone.rest_T @ tip)
        tips.append(moved[:3])
    out = np.concatenate(tips)"""
