"""target: transformed_tips. Vectorised: gathers T[b], rest_T[b] and the lengths, one einsum for all tips, then ravel."""
import numpy as np


def transformed_tips(skeleton, b):
    b = np.asarray(b, dtype=int).reshape(-1)
    T = forward_kinematics(skeleton)
    rest = np.array([skeleton[i].rest_T for i in b]).reshape(-1, 4, 4)
    tips = np.zeros((len(b), 4))
    tips[:, 0] = [skeleton[i].length for i in b]
    tips[:, 3] = 1.0
    return np.einsum("kij,kjl,kl->ki", T[b], rest, tips)[:, :3].ravel()
