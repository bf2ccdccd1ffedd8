"""target: euler_angles_to_transform. The twist matrix has its sines swapped ([[1,0,0],[0,c,s],[0,-s,c]]), a left-handed rotation (by -θ) about x."""
FIND = """        R[1, 2] = -math.sin(a)
        R[2, 1] = math.sin(a)"""
REPLACE = """        R[1, 2] = math.sin(a)
        R[2, 1] = -math.sin(a)"""
