"""write_rig: save a Rig in the course's JSON + mesh + DMAT format (see read_rig)."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .dmat import write_dmat
from .mesh_io import write_mesh
from .rig import Rig
from .rig_error import RigError
from .validate_skeleton import FILE_FIELD_NAMES, validate_skeleton

# JSON has no infinity; the course writes this for "no joint limit".
NO_LIMIT = 1e10


def write_rig(path, rig: Rig, mesh_format: str = "ply", binary: bool = True):
    """Write ``rig`` to ``path`` (a .json) with its mesh and weights beside it.

    The mesh goes to ``<stem>.<mesh_format>`` (binary PLY by default) and the
    weights, when present, to ``<stem>.dmat`` (ASCII, exact to the last bit).
    Infinite joint limits are written as ``±1e10``; a bone's ``xzx`` is
    written only when it is not all zero. Returns the list of files written.

    Raises
    ------
    RigError
        For a bad skeleton (see validate_skeleton), ``W`` rows not matching
        ``V``, or NaN or infinity in an animation key; checked before any
        file is written.
    """
    path = Path(path)
    validate_skeleton(rig.skeleton, None if rig.W is None else rig.W.shape[1],
                      where=f"{path.name}: bones", field_names=FILE_FIELD_NAMES,
                      angles_within_limits=True)   # as read_rig checks them
    if rig.W is not None and len(rig.W) != len(rig.V):
        raise RigError(f"{path.name}: weights: W has {len(rig.W)} rows but V "
                       f"has {len(rig.V)} vertices")
    mesh_path = path.with_suffix("." + mesh_format)
    weights_path = path.with_suffix(".dmat")
    doc = {"model": {"file": mesh_path.name}}
    if rig.W is not None:
        doc["weights"] = {"file": weights_path.name}

    def limits(values):
        return np.clip(values, -NO_LIMIT, NO_LIMIT).tolist()

    doc["fk_animation"] = [
        {"bone_id": b, "keys": [{"t": float(t), "xzx": np.asarray(x, float).tolist()}
                                for t, x in keys]}
        for b, keys in enumerate(rig.fk_anim) if keys]
    doc["ik_constraints"] = [int(b) for b in rig.ik_constraints]
    bones = []
    for bone in rig.skeleton:
        entry = {"parent_id": int(bone.parent_index), "weight_id": int(bone.weight_index),
                 "length": float(bone.length), "xzx_min": limits(bone.xzx_min),
                 "xzx_max": limits(bone.xzx_max), "rest_T": bone.rest_T.tolist()}
        if np.any(bone.xzx != 0):
            entry["xzx"] = bone.xzx.tolist()
        bones.append(entry)
    doc["bones"] = bones
    try:
        text = _one_item_per_line(doc)
    except ValueError:  # the skeleton is checked, so it is a key
        raise RigError(f"{path.name}: fk_animation: a key holds NaN or infinity, "
                       "which JSON cannot store") from None

    write_mesh(mesh_path, rig.V, rig.F, binary=binary)
    written = [path, mesh_path]
    if rig.W is not None:
        write_dmat(weights_path, rig.W)
        written.append(weights_path)
    path.write_text(text + "\n", encoding="utf-8")
    return written


def _one_item_per_line(doc: dict) -> str:
    """JSON text with one top-level key per line, and one bone or animated
    bone per line inside the lists, so diffs of generated rigs stay readable."""
    def compact(value):
        return json.dumps(value, separators=(",", ":"), allow_nan=False)

    lines = []
    for key, value in doc.items():
        if isinstance(value, list) and value and isinstance(value[0], dict):
            items = ",\n  ".join(compact(item) for item in value)
            lines.append(f" {json.dumps(key)}: [\n  {items}\n ]")
        else:
            lines.append(f" {json.dumps(key)}: {compact(value)}")
    return "{\n" + ",\n".join(lines) + "\n}"
