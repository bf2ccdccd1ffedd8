"""Names for the bones of the lecture page's menus: "index 2" rather than "bone 11".

``bone_names(rig)`` takes, in this order:

1. the rig file's own names (``bones[i].name`` in its JSON, when every bone
   has one: the course's format allows extra fields);
2. for our bundled rigs (data/generate_rigs.py builds them in a fixed
   order), the names of their parts: the hand's "wrist", "thumb 1".."thumb 3",
   "index 0" (the metacarpal, in the palm) .. "index 3" (the fingertip), ...;
3. otherwise "bone 3 (child of 1)".

An effector (``rig.ik_constraints``) gets ", effector" after its name.
"""
from __future__ import annotations

import json

import numpy as np

_HAND_FINGERS = ("index", "middle", "ring", "little")       # generate_rigs.FINGERS, in order
OURS = {
    "robot-arm": ["pedestal", "turntable", "shoulder", "elbow", "wrist roll", "wrist pitch", "tool"],
    "desk-lamp": ["base", "lower arm", "upper arm", "head"],
    "hand": (["wrist", "thumb 1", "thumb 2", "thumb 3"]
             + [f"{finger} {j}" for finger in _HAND_FINGERS for j in range(4)]),
}
"""Our rigs' bone names in bone order (the tentacle's are "segment 1" .. "segment 24")."""


def _from_file(rig):
    if getattr(rig, "path", None) is None:
        return None
    try:
        bones = json.loads(rig.path.read_text(encoding="utf-8"))["bones"]
        names = [str(bone["name"]) for bone in bones]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return names if len(names) == len(rig.skeleton) else None


def _ours(rig, bundled: bool):
    if not bundled:
        return None
    if rig.name == "tentacle":
        return [f"segment {i + 1}" for i in range(len(rig.skeleton))]
    names = OURS.get(rig.name)
    return list(names) if names is not None and len(names) == len(rig.skeleton) else None


def bone_names(rig, bundled: bool = False) -> list[str]:
    """One label per bone of ``rig`` (see the module docstring).

    ``bundled``: the rig is one of ours (``kinlib.bundled_rig``), so its
    name says how it was built.
    """
    effectors = set(np.asarray(rig.ik_constraints).reshape(-1).tolist())
    names = _from_file(rig) or _ours(rig, bundled)
    labels = []
    for i, bone in enumerate(rig.skeleton):
        if names is not None:
            label = names[i]
        else:
            label = f"bone {i} ({'root' if bone.parent_index == -1 else f'child of {bone.parent_index}'})"
        labels.append(label + (", effector" if i in effectors else ""))
    return labels
