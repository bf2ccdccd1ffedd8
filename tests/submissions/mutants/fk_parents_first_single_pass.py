"""target: forward_kinematics. Never waits for a parent: reads T[p] whether or not it is done, so the sweep is one pass over the list that assumes every parent comes before its children; a parent listed later is still all zeros when its child reads it."""
FIND = """            if p == -1:
                parent_T = np.eye(4)
            elif done[p]:
                parent_T = T[p]
            else:
                continue"""
REPLACE = """            if p == -1:
                parent_T = np.eye(4)
            else:
                parent_T = T[p]"""
