"""target: kinematics_jacobian. Divides the difference by the step in radians (np.radians(h)), giving length per radian instead of per degree (180/pi too large)."""
FIND = """        J[:, j] = (x1 - x0) / STEP"""
REPLACE = """        J[:, j] = (x1 - x0) / np.radians(STEP)"""
