"""target: forward_kinematics. Sweeps the bone list at most m - 1 times (one too few): a chain of all m bones listed from its tip to its root needs m sweeps, so the tip keeps a zero transform."""
FIND = """    remaining = m
    while remaining > 0:"""
REPLACE = """    remaining = m
    for sweep in range(max(m - 1, 1)):
        if remaining == 0:
            break"""
