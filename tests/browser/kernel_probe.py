"""Code the browser tests run *inside a notebook's kernel*, to read the views' state.

It is sent as text (``KERNEL_PROBE``) and defines ``_kin_probe(...)``, which
prints one JSON line. It finds the 3D views the way a user sees them: the
values of the cells' last lines (IPython's ``Out``), in execution order,
which is the order of their canvases on the page. For every view it gives
the screen position (pixels in its canvas) of each bone's middle, of the
effectors and of the targets, projected with the view's camera as three.js
does it.
"""
from pathlib import Path

KERNEL_PROBE = Path(__file__).read_text(encoding="utf-8").split("# --- kernel side ---\n", 1)[1]

# --- kernel side ---
import gc as _kin_gc
import json as _kin_json

import numpy as _kin_np


def _kin_views():
    """[(RigView, demo or None)] of the displayed views, in execution order."""
    import pythreejs
    from kinlib.views import RigView
    owners = {id(o.renderer): o for o in _kin_gc.get_objects() if isinstance(o, RigView)}
    found = []

    def renderers(widget):
        if isinstance(widget, pythreejs.Renderer):
            yield widget
        for child in getattr(widget, "children", ()) or ():
            if hasattr(child, "children") or isinstance(child, pythreejs.Renderer):
                yield from renderers(child)

    for key in sorted(Out):
        value = Out[key]
        for renderer in renderers(getattr(value, "widget", value)):
            if id(renderer) in owners:
                found.append((owners[id(renderer)], value))
    return found


def _kin_screen(view, points_rig):
    """(n, 2) pixel positions in the view's canvas of points in rig coordinates."""
    camera = view.camera
    x, y, z, w = camera.quaternion
    R = _kin_np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                       [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                       [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    world = _kin_np.asarray(points_rig, dtype=float).reshape(-1, 3) - view.centre
    local = (world - _kin_np.asarray(camera.position)) @ R           # R^T (p - eye)
    focal = 1 / _kin_np.tan(_kin_np.radians(camera.fov) / 2)
    ndc_x = focal / camera.aspect * local[:, 0] / -local[:, 2]
    ndc_y = focal * local[:, 1] / -local[:, 2]
    width, height = view.renderer.width, view.renderer.height
    return _kin_np.stack([(ndc_x + 1) / 2 * width, (1 - ndc_y) / 2 * height], axis=1)


def _kin_probe(index=None):
    """Print JSON: for each view (or only view ``index``) its size, the
    screen positions of bone middles, effectors and targets, and (IK demos)
    the effectors and targets in rig coordinates."""
    report = []
    for i, (view, demo) in enumerate(_kin_views()):
        if index is not None and i != index:
            continue
        T = view.transforms
        middles = [(T_b @ bone.rest_T @ [bone.length / 2, 0, 0, 1])[:3]
                   for bone, T_b in zip(view.rig.skeleton, T)]
        targets = view.targets
        report.append({
            "index": i, "rig": view.rig.name,
            "width": view.renderer.width, "height": view.renderer.height,
            "bone_middles_px": _kin_screen(view, middles).tolist() if middles else [],
            "effectors": view.effectors.tolist(),
            "effectors_px": _kin_screen(view, view.effectors).tolist() if len(view.effectors) else [],
            "targets": None if targets is None else targets.tolist(),
            "targets_px": None if targets is None else _kin_screen(view, targets).tolist(),
            "scale": view.scale,
            "ik": hasattr(demo, "targets"),
            "message": view.message,
            "energy": getattr(getattr(demo, "energy_label", None), "value", None),
        })
    print(_kin_json.dumps(report))


def _kin_reachable(index, degrees):
    """Print JSON: where effector 0 of IK view ``index`` would be (rig coordinates
    and pixels) with every angle turned by ``degrees`` from the current pose
    within its limits: a point the solver can reach."""
    from kinlib.views.posing import set_angles, tips_from_transforms
    from kinlib.workbook import solution
    view, demo = _kin_views()[index]
    skeleton = view.rig.skeleton
    low = _kin_np.concatenate([bone.xzx_min for bone in skeleton])
    high = _kin_np.concatenate([bone.xzx_max for bone in skeleton])
    angles = _kin_np.clip(_kin_np.asarray(demo.angles, dtype=float) + degrees, low, high)
    posed = [bone.copy() for bone in skeleton]
    set_angles(posed, angles)
    tip = tips_from_transforms(skeleton, solution("forward_kinematics")(posed),
                               [view.rig.ik_constraints[0]])
    print(_kin_json.dumps({"point": tip[0].tolist(), "px": _kin_screen(view, tip)[0].tolist()}))
