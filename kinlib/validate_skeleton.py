"""validate_skeleton: reject skeletons the kinematics functions cannot use."""
from __future__ import annotations

import numpy as np

from .bone import Skeleton, topological_order
from .rig_error import RigError

# How far from exactly rigid a rest_T may be: the course rigs are rigid to
# ~1e-15; 1e-6 still admits matrices stored in single precision (~1e-7).
RIGID_TOLERANCE = 1e-6

# Attribute names of Bone as they are spelled in the course's JSON files.
FILE_FIELD_NAMES = {"parent_index": "parent_id", "weight_index": "weight_id"}


def validate_skeleton(skeleton: Skeleton, weight_columns: int | None = None, *,
                      where: str = "skeleton", field_names: dict | None = None):
    """Check a skeleton; raise RigError naming the first bad bone and field.

    Parameters
    ----------
    skeleton : list of Bone
    weight_columns : int, optional
        Number of columns of the weights matrix; when given, every
        ``weight_index`` must be ``-1`` or below it.
    where : str
        Prefix of error messages, e.g. ``"lamp.json: bones"``.
    field_names : dict, optional
        Spelling of fields in messages (``FILE_FIELD_NAMES`` for rig files).

    Checks: at least one bone and one root; parents in range and acyclic;
    ``rest_T`` finite and rigid (orthonormal rotation with det +1, last row
    ``0 0 0 1``, within ``RIGID_TOLERANCE``); ``length`` finite and ``>= 0``;
    angles and limits not NaN, ``xzx_min <= xzx_max``; weight indices in range.
    """
    names = field_names or {}

    def fail(i, attr, message):
        raise RigError(f"{where}[{i}].{names.get(attr, attr)}: {message}")

    if len(skeleton) == 0:
        raise RigError(f"{where}: the skeleton has no bones")
    m = len(skeleton)
    for i, bone in enumerate(skeleton):
        if not -1 <= bone.parent_index < m:
            fail(i, "parent_index", f"{bone.parent_index} is not -1 or a bone "
                 f"index in 0..{m - 1}")
        if bone.parent_index == i:
            fail(i, "parent_index", "a bone cannot be its own parent")
        T = bone.rest_T
        if not np.all(np.isfinite(T)):
            fail(i, "rest_T", "contains NaN or infinity")
        if np.max(np.abs(T[3] - [0, 0, 0, 1])) > RIGID_TOLERANCE:
            fail(i, "rest_T", f"last row must be 0 0 0 1, got {T[3].tolist()}")
        R = T[:3, :3]
        error = np.max(np.abs(R.T @ R - np.eye(3)))
        if error > RIGID_TOLERANCE:
            fail(i, "rest_T", f"rotation part is not orthonormal "
                 f"(max |RᵀR - I| = {error:.3g} > {RIGID_TOLERANCE:g})")
        if np.linalg.det(R) < 0:
            fail(i, "rest_T", "rotation part is a reflection (det < 0)")
        if not np.isfinite(bone.length) or bone.length < 0:
            fail(i, "length", f"must be a finite number >= 0, got {bone.length}")
        for attr in ("xzx", "xzx_min", "xzx_max"):
            if np.any(np.isnan(getattr(bone, attr))):
                fail(i, attr, f"contains NaN: {getattr(bone, attr).tolist()}")
        if np.any(bone.xzx_min > bone.xzx_max):
            fail(i, "xzx_min", f"{bone.xzx_min.tolist()} exceeds xzx_max "
                 f"{bone.xzx_max.tolist()}")
        if bone.weight_index < -1 or (weight_columns is not None
                                      and bone.weight_index >= weight_columns):
            limit = "" if weight_columns is None else f" (W has {weight_columns} columns)"
            fail(i, "weight_index", f"{bone.weight_index} is not -1 or a "
                 f"column of W{limit}")
    try:
        topological_order(skeleton)
    except RigError as error:  # re-word with this caller's names
        i = int(str(error).split("[", 1)[1].split("]", 1)[0])
        fail(i, "parent_index", str(error).split(": ", 1)[1])
