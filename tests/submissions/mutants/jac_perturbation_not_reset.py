"""target: kinematics_jacobian. Makes the perturbed copy of the angles once, before the loop, so column j is taken at a + h (e_0 + ... + e_j)."""
FIND = """    for j in range(len(angles)):
        bumped = angles.copy()"""
REPLACE = """    bumped = angles.copy()
    for j in range(len(angles)):"""
