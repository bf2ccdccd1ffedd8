"""Where a posed rig's points are: for the tests of the views' framing."""
import numpy as np

from autograder import reference


def reached_points(rig, A):
    """The skin (reference LBS), tails and tips of ``rig`` posed at ``A``, (n, 3)."""
    posed = reference.copy_skeleton_at(rig.skeleton, A)
    T = reference.forward_kinematics(posed)
    U = reference.linear_blend_skinning(rig.V, posed, T, rig.W)
    tails = np.array([(T[b] @ bone.rest_T)[:3, 3] for b, bone in enumerate(posed)])
    tips = reference.transformed_tips(posed, np.arange(len(posed))).reshape(-1, 3)
    return np.vstack([U, tails, tips])
