"""target: copy_skeleton_at. Poses the input bones (bone.xzx = ...) and then returns copies of them, so the caller's skeleton is changed."""
FIND = """    for i, bone in enumerate(skeleton):
        new_skeleton.append(Bone(parent_index=bone.parent_index,"""
REPLACE = """    for i, bone in enumerate(skeleton):
        bone.xzx = A[3 * i:3 * i + 3].copy()
        new_skeleton.append(Bone(parent_index=bone.parent_index,"""
