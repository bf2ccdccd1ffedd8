"""plot_skeleton: a quick matplotlib picture of a skeleton at rest (no student code needed)."""
from __future__ import annotations

import numpy as np


def rest_tails_and_tips(skeleton):
    """Rest positions of every bone's tail and tip.

    Returns
    -------
    tails, tips : (m, 3) float arrays
        ``rest_T @ [0, 0, 0, 1]`` and ``rest_T @ [length, 0, 0, 1]`` per bone.
    """
    tails = np.array([bone.rest_T[:3, 3] for bone in skeleton])
    tips = np.array([bone.rest_T[:3, :3] @ [bone.length, 0, 0] + bone.rest_T[:3, 3]
                     for bone in skeleton])
    return tails, tips


def plot_skeleton(rig, ax=None, mesh_alpha=0.15):
    """Draw a rig's mesh (faint) and its bones at rest on a 3D matplotlib axis.

    Bones are drawn from tail (dot) to tip; effectors (``rig.ik_constraints``)
    are marked with a star. The rigs are modelled y-up, matplotlib draws
    z-up, so the picture's vertical axis shows y. Returns the axis.
    """
    def up(points):  # (x, y, z) -> (x, z, y) for matplotlib's z-up view
        return np.asarray(points)[..., [0, 2, 1]]

    import matplotlib.pyplot as plt

    if ax is None:
        ax = plt.figure(figsize=(6, 6)).add_subplot(projection="3d")
    if mesh_alpha > 0 and len(rig.F):
        ax.plot_trisurf(*up(rig.V).T, triangles=rig.F, color="0.7", alpha=mesh_alpha, linewidth=0)
    tails, tips = (up(p) for p in rest_tails_and_tips(rig.skeleton))
    for tail, tip in zip(tails, tips):
        ax.plot(*np.transpose([tail, tip]), color="tab:blue", linewidth=2)
    ax.scatter(*tails.T, color="tab:blue", s=12)
    if len(rig.ik_constraints):
        ax.scatter(*tips[rig.ik_constraints].T, color="tab:red", marker="*", s=80)
    low, high = up(rig.V).min(axis=0), up(rig.V).max(axis=0)
    centre, radius = (low + high) / 2, (high - low).max() / 2
    ax.set(xlim=(centre[0] - radius, centre[0] + radius),
           ylim=(centre[1] - radius, centre[1] + radius),
           zlim=(centre[2] - radius, centre[2] + radius), title=rig.name,
           xlabel="x", ylabel="z", zlabel="y")
    ax.set_box_aspect((1, 1, 1))
    return ax
