"""target: copy_skeleton_at. Copies the bones with copy.copy (shallow), so rest_T and the limits arrays are shared with the input skeleton."""
PATCHES = [
    ("""import math""",
     """import copy
import math"""),
    ("""        new_skeleton.append(Bone(parent_index=bone.parent_index,
                                 weight_index=bone.weight_index,
                                 rest_T=bone.rest_T.copy(),
                                 length=bone.length,
                                 xzx=A[3 * i:3 * i + 3].copy(),
                                 xzx_min=bone.xzx_min.copy(),
                                 xzx_max=bone.xzx_max.copy()))""",
     """        new_bone = copy.copy(bone)
        new_bone.xzx = A[3 * i:3 * i + 3].copy()
        new_skeleton.append(new_bone)"""),
]
