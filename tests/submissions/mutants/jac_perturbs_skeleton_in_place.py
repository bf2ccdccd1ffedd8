"""target: kinematics_jacobian. Bumps bone.xzx in place and never undoes it (each column is measured from the tips just before its bump), so the numbers are nearly right but the caller's skeleton comes back changed."""
FIND = """        bumped = angles.copy()
        bumped[j] = bumped[j] + STEP
        x1 = transformed_tips(copy_skeleton_at(skeleton, bumped), b)"""
REPLACE = """        x0 = transformed_tips(skeleton, b)
        skeleton[j // 3].xzx[j % 3] += STEP
        x1 = transformed_tips(skeleton, b)"""
