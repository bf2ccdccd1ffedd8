"""target: kinematics_jacobian. Central differences (x(a + h e_j) - x(a - h e_j)) divided by h instead of 2h, so J comes out doubled."""
FIND = """        x1 = transformed_tips(copy_skeleton_at(skeleton, bumped), b)
        J[:, j] = (x1 - x0) / STEP"""
REPLACE = """        x1 = transformed_tips(copy_skeleton_at(skeleton, bumped), b)
        bumped[j] = angles[j] - STEP
        x_minus = transformed_tips(copy_skeleton_at(skeleton, bumped), b)
        J[:, j] = (x1 - x_minus) / STEP"""
