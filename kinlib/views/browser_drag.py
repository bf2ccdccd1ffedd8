"""BrowserDrag: drag IK targets in the browser, skin the mesh there too.

A small anywidget (its JavaScript is ``browser_drag.js`` beside this file,
shipped in the package: nothing is fetched at run time) that takes over the
mouse on a RigView's picture for ``IKTargets(press_to_drag=True)``: a press
on a target grabs it in the browser, the target follows the mouse on the
plane through it that faces the camera, the newest target goes to the kernel
(``targets``) at most once per animation frame, and the kernel answers with
the bones' transforms only (``pose``); the browser then skins the mesh by
linear blend skinning with each vertex's 4 largest weights (``skin_bones``,
``skin_weights``: ``top_bone_weights(skeleton, W)``, sent once).

Until the JavaScript reports ``ready`` the kernel keeps drawing through
pythreejs (RigView's usual path). For the browser tests and the benchmark the
JavaScript keeps ``window.kinBrowserDrags``, one entry per widget.

Design notes: docs/internals.md, section kinlib/views/browser_drag.py.
"""
from __future__ import annotations

from pathlib import Path

import anywidget
import numpy as np
import traitlets
from ipywidgets import widget_serialization

from .geometry import three_matrix

SKIN_INFLUENCES = 4
"""Bone weights per vertex the browser blends (the largest ones)."""
DRAG_PIXEL_RATIO = 0.35
"""Pixel ratio of the picture while a target is held (software WebGL draws 4x fewer
pixels); the full ratio comes back on release."""


def top_bone_weights(skeleton, W, influences: int = SKIN_INFLUENCES):
    """Each vertex's ``influences`` largest bone weights, for the browser's skinning.

    A bone ``j`` weighs ``W[i, weight_index_j]`` on vertex ``i`` (0 for
    ``weight_index == -1``), as in ``linear_blend_skinning``.

    Returns
    -------
    bones : (n, influences) int32 ndarray
        Bone indices, ``-1`` where fewer bones weigh on the vertex.
    weights : (n, influences) float32 ndarray
        Their weights (0 where ``bones`` is -1). Where a vertex has at most
        ``influences`` nonzero weights, blending these equals full LBS.
    """
    W = np.asarray(W, dtype=float)
    n, m = W.shape[0], len(skeleton)
    per_bone = np.zeros((n, max(m, 1)))
    for j, bone in enumerate(skeleton):
        if 0 <= bone.weight_index < W.shape[1]:
            per_bone[:, j] = W[:, bone.weight_index]
    count = min(influences, per_bone.shape[1])
    order = np.argsort(-np.abs(per_bone), axis=1, kind="stable")[:, :count]
    chosen = np.take_along_axis(per_bone, order, axis=1)
    bones = np.full((n, influences), -1, dtype=np.int32)
    weights = np.zeros((n, influences), dtype=np.float32)
    nonzero = chosen != 0
    bones[:, :count] = np.where(nonzero, order, -1)
    weights[:, :count] = np.where(nonzero, chosen, 0.0)
    return bones, weights


def _refs():
    """A synced list of widget references (pythreejs objects)."""
    return traitlets.List(traitlets.Instance(object, allow_none=True)).tag(
        sync=True, **widget_serialization)


class BrowserDrag(anywidget.AnyWidget):
    """The browser side of dragging a RigView's IK targets (see the module docstring).

    Parameters
    ----------
    view : RigView
        The view whose targets are dragged and whose skin the browser deforms.
    targets : (k, 3) array_like
        The targets to start from, in the rig's coordinates.
    handle_radius : float
        A press within this distance of a target (in the rig's units, seen
        from the camera) grabs it.

    Traits synced with the browser
    ------------------------------
    targets : list of k [x, y, z]
        The targets, rig coordinates; set by the browser while dragging, by
        the kernel for sliders and Reset.
    held : int
        The target held by the mouse now (-1: none); set by the browser.
    ready : bool
        The JavaScript runs (set by the browser once); RigView switches to
        sending ``pose`` only then.
    pose : dict
        ``{"T": m*16 floats (three.js order), "tips": k*3 floats, "seq": int}``,
        set by the kernel after each solve.
    """

    _esm = Path(__file__).with_name("browser_drag.js")

    renderer = traitlets.Instance(object).tag(sync=True, **widget_serialization)
    target_dots = _refs()
    effector_dots = _refs()
    bone_meshes = _refs()
    target_links = _refs()
    target_lines = traitlets.Instance(object, allow_none=True).tag(sync=True, **widget_serialization)
    mesh = traitlets.Instance(object, allow_none=True).tag(sync=True, **widget_serialization)
    offset = traitlets.List(traitlets.Float()).tag(sync=True)
    handle_radius = traitlets.Float(0.0).tag(sync=True)
    drag_pixel_ratio = traitlets.Float(DRAG_PIXEL_RATIO).tag(sync=True)
    rest_matrices = traitlets.List(traitlets.Float()).tag(sync=True)
    rest_vertices = traitlets.Bytes(b"").tag(sync=True)
    skin_bones = traitlets.Bytes(b"").tag(sync=True)
    skin_weights = traitlets.Bytes(b"").tag(sync=True)
    targets = traitlets.List(traitlets.List(traitlets.Float())).tag(sync=True)
    held = traitlets.Int(-1).tag(sync=True)
    ready = traitlets.Bool(False).tag(sync=True)
    pose = traitlets.Dict().tag(sync=True)

    def __init__(self, view, targets, handle_radius: float):
        skin = {}
        if view.mesh is not None and view.rig.W is not None:
            bones, weights = top_bone_weights(view.rig.skeleton, view.rig.W)
            skin = {"rest_vertices": np.asarray(view.rig.V, dtype=np.float32).tobytes(),
                    "skin_bones": bones.tobytes(), "skin_weights": weights.tobytes()}
        super().__init__(
            renderer=view.renderer, target_dots=list(view.target_dots),
            effector_dots=list(view.effector_dots), bone_meshes=list(view.bone_meshes),
            target_links=list(view.target_links), target_lines=view.target_lines,
            mesh=view.mesh if skin else None, offset=[float(-c) for c in view.centre],
            handle_radius=float(handle_radius),
            rest_matrices=[c for bone in view.rig.skeleton for c in three_matrix(bone.rest_T)],
            targets=_as_lists(targets), **skin)

    @property
    def skins(self) -> bool:
        """The browser deforms the skin (the view has a mesh and weights)."""
        return self.mesh is not None

    def send_pose(self, T, tips):
        """Send the bones' transforms ``T`` (m, 4, 4) and the effectors ``tips`` (k, 3)."""
        flat = [c for T_b in np.asarray(T, dtype=float) for c in three_matrix(T_b)]
        self.pose = {"T": flat, "tips": [float(c) for c in np.asarray(tips, dtype=float).reshape(-1)],
                     "seq": int(self.pose.get("seq", 0)) + 1}


def _as_lists(points):
    return [[float(c) for c in point] for point in np.asarray(points, dtype=float).reshape(-1, 3)]
