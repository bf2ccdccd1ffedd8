"""target: kinematics_jacobian. Bumps bone.xzx in place and never undoes it (each column is measured from the tips just before its bump), so the numbers are nearly right but the caller's skeleton comes back changed."""
import numpy as np


def kinematics_jacobian(skeleton, b):
    h = 1e-7
    m = len(skeleton)
    x = transformed_tips(skeleton, b)
    J = np.zeros((len(x), 3 * m))
    for j in range(3 * m):
        before = transformed_tips(skeleton, b)
        skeleton[j // 3].xzx[j % 3] += h
        J[:, j] = (transformed_tips(skeleton, b) - before) / h
    return J
