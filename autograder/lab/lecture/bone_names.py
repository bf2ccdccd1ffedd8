"""Names for the bones of the lecture page's menus: "index 2" rather than "bone 11".

``bone_names(rig)`` takes, in this order:

1. the rig file's own names (``bones[i].name`` in its JSON, checked by
   ``kinlib.read_rig``): our bundled rigs have them (data/generate_rigs.py
   writes its ``BONE_NAMES`` into them: the hand's "wrist", "thumb 1" ..
   "thumb 3", "index 0" (the metacarpal, in the palm) .. "index 3" (the
   fingertip), ...), and the course's format allows them;
2. otherwise (the course's rigs have none) "bone 3 (child of 1)".

An effector (``rig.ik_constraints``) gets ", effector" after its name.
"""
from __future__ import annotations

import numpy as np

from kinlib.read_rig import read_bone_names
from kinlib.rig_error import RigError


def _from_file(rig):
    if getattr(rig, "path", None) is None:
        return None
    try:
        names = read_bone_names(rig.path)
    except (OSError, RigError):
        return None
    return names if names is not None and len(names) == len(rig.skeleton) else None


def bone_names(rig, bundled: bool = False) -> list[str]:
    """One label per bone of ``rig`` (see the module docstring).

    ``bundled`` is accepted for the callers that still pass it and changes
    nothing: a bundled rig's names are in its file now.
    """
    effectors = set(np.asarray(rig.ik_constraints).reshape(-1).tolist())
    names = _from_file(rig)
    labels = []
    for i, bone in enumerate(rig.skeleton):
        if names is not None:
            label = names[i]
        else:
            label = f"bone {i} ({'root' if bone.parent_index == -1 else f'child of {bone.parent_index}'})"
        labels.append(label + (", effector" if i in effectors else ""))
    return labels
