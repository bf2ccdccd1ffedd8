"""validate_skeleton: reject skeletons the kinematics functions cannot use."""
from __future__ import annotations

import numpy as np

from .bone import Bone, Skeleton
from .rig_error import RigError

# How far from exactly rigid a rest_T may be: the course rigs are rigid to
# ~1e-15; 1e-6 still admits matrices stored in single precision (~1e-7).
RIGID_TOLERANCE = 1e-6

# Attribute names of Bone as they are spelled in the course's JSON files.
FILE_FIELD_NAMES = {"parent_index": "parent_id", "weight_index": "weight_id"}


def validate_skeleton(skeleton: Skeleton, weight_columns: int | None = None, *,
                      where: str = "skeleton", field_names: dict | None = None,
                      angles_within_limits: bool = False):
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
    angles_within_limits : bool
        Also require ``xzx_min <= xzx <= xzx_max`` (a rig file's rest pose;
        a pose being edited may be outside until it is projected).

    Checks: at least one bone and one root; parents in range and acyclic;
    indices are integers and arrays have the shapes of Bone; ``rest_T``
    finite and rigid (orthonormal rotation with det +1, last row ``0 0 0 1``,
    within ``RIGID_TOLERANCE``); ``length`` finite and ``>= 0``; angles
    ``xzx`` finite, limits not NaN, ``xzx_min <= xzx_max``, ``xzx_min``
    never ``+inf`` and ``xzx_max`` never ``-inf`` (``-inf``/``+inf`` means no
    limit; an infinite bound on the wrong side makes IK's angles infinite);
    weight indices in range and no column used by two bones (linear blend
    skinning would count it twice). Time and memory O(m).
    """
    names = field_names or {}

    def fail(i, attr, message):
        raise RigError(f"{where}[{i}].{names.get(attr, attr)}: {message}")

    if len(skeleton) == 0:
        raise RigError(f"{where}: the skeleton has no bones")
    m = len(skeleton)
    weight_owner = {}   # weight index -> the bone that has it
    for i, bone in enumerate(skeleton):
        # Bone() converts its fields, but they may have been reassigned since.
        if not isinstance(bone, Bone):
            raise RigError(f"{where}[{i}]: expected a Bone, got {type(bone).__name__}")
        _check_types_and_shapes(bone, i, fail)
        T, xzx, low, high = (np.asarray(a, dtype=float) for a in
                             (bone.rest_T, bone.xzx, bone.xzx_min, bone.xzx_max))
        _check_parent_index(bone.parent_index, i, m, fail)
        _check_rest_T(T, i, fail)
        if not np.isfinite(bone.length) or bone.length < 0:
            fail(i, "length", f"must be a finite number >= 0, got {bone.length}")
        _check_angles(xzx, low, high, i, fail, angles_within_limits)
        _check_weight_index(bone.weight_index, i, weight_columns, weight_owner, fail)
    if all(bone.parent_index != -1 for bone in skeleton):
        raise RigError(f"{where}: no root: no bone has "
                       f"{names.get('parent_index', 'parent_index')} -1")
    _check_every_bone_reaches_a_root(skeleton, fail)


# ---- the checks of one bone, in the order validate_skeleton makes them ----------
# ``fail(i, attr, message)`` raises the RigError naming bone i's field.

def _check_types_and_shapes(bone: Bone, i: int, fail) -> None:
    """Integer indices; rest_T (4, 4) and the three angle fields (3,)."""
    for attr in ("parent_index", "weight_index"):
        if not isinstance(getattr(bone, attr), (int, np.integer)):
            fail(i, attr, f"expected an integer, got {getattr(bone, attr)!r}")
    for attr, shape in (("rest_T", (4, 4)), ("xzx", (3,)), ("xzx_min", (3,)),
                        ("xzx_max", (3,))):
        if np.shape(getattr(bone, attr)) != shape:
            fail(i, attr, f"expected shape {shape}, got {np.shape(getattr(bone, attr))}")


def _check_parent_index(parent: int, i: int, m: int, fail) -> None:
    """-1 or another bone's index in 0..m-1."""
    if not -1 <= parent < m:
        fail(i, "parent_index", f"{parent} is not -1 or a bone "
             f"index in 0..{m - 1}")
    if parent == i:
        fail(i, "parent_index", "a bone cannot be its own parent")


def _check_rest_T(T: np.ndarray, i: int, fail) -> None:
    """Finite and rigid: last row 0 0 0 1, an orthonormal rotation with det +1 (RIGID_TOLERANCE)."""
    if not np.all(np.isfinite(T)):
        fail(i, "rest_T", "contains NaN or infinity")
    if np.max(np.abs(T[3] - [0, 0, 0, 1])) > RIGID_TOLERANCE:
        fail(i, "rest_T", f"last row must be 0 0 0 1, got {T[3].tolist()}")
    rotation = T[:3, :3]
    with np.errstate(over="ignore", invalid="ignore"):   # finite but huge: inf, refused below
        error = np.max(np.abs(rotation.T @ rotation - np.eye(3)))
    if not error <= RIGID_TOLERANCE:   # (not >: NaN from inf - inf must fail too)
        fail(i, "rest_T", f"rotation part is not orthonormal "
             f"(max |RᵀR - I| = {error:.3g} > {RIGID_TOLERANCE:g})")
    if np.linalg.det(rotation) < 0:
        fail(i, "rest_T", "rotation part is a reflection (det < 0)")


def _check_angles(xzx, low, high, i: int, fail, angles_within_limits: bool) -> None:
    """xzx finite; limits not NaN, min <= max, min never +inf, max never -inf;
    xzx within them if ``angles_within_limits``."""
    if not np.all(np.isfinite(xzx)):
        fail(i, "xzx", f"contains NaN or infinity: {xzx.tolist()}")
    for attr, limit in (("xzx_min", low), ("xzx_max", high)):  # inf: no limit
        if np.any(np.isnan(limit)):
            fail(i, attr, f"contains NaN: {limit.tolist()}")
    if np.any(low > high):
        fail(i, "xzx_min", f"{low.tolist()} exceeds xzx_max {high.tolist()}")
    if np.any(low == np.inf):
        fail(i, "xzx_min", f"a lower limit cannot be +infinity: {low.tolist()}")
    if np.any(high == -np.inf):
        fail(i, "xzx_max", f"an upper limit cannot be -infinity: {high.tolist()}")
    if angles_within_limits and np.any((xzx < low) | (xzx > high)):
        fail(i, "xzx", f"{xzx.tolist()} is outside the limits "
             f"xzx_min {low.tolist()} .. xzx_max {high.tolist()}")


def _check_weight_index(weight_index: int, i: int, weight_columns, weight_owner: dict,
                        fail) -> None:
    """-1 or a column of W (below ``weight_columns`` when known) that no earlier
    bone has; records it in ``weight_owner`` (column -> bone)."""
    if weight_index < -1 or (weight_columns is not None and weight_index >= weight_columns):
        limit = "" if weight_columns is None else f" (W has {weight_columns} columns)"
        fail(i, "weight_index", f"{weight_index} is not -1 or a "
             f"column of W{limit}")
    if weight_index != -1:
        if weight_index in weight_owner:
            fail(i, "weight_index", f"column {weight_index} of W is already "
                 f"bone {weight_owner[weight_index]}'s")
        weight_owner[weight_index] = i


def _check_every_bone_reaches_a_root(skeleton: Skeleton, fail) -> None:
    """No cycle of parents: following the parents up from any bone ends at a root."""
    # Follow the parents up from each bone until a root or a bone known to
    # reach one (so each bone is walked once: O(m)); meeting a bone of the
    # same walk again is a cycle.
    m = len(skeleton)
    reaches_root = [False] * m
    walk_of = [-1] * m
    for i in range(m):
        path, j = [], i
        while j != -1 and not reaches_root[j]:
            if walk_of[j] == i:
                fail(i, "parent_index", f"bone {i} is on a cycle of parents (or below "
                     "one) and reaches no root")
            walk_of[j] = i
            path.append(j)
            j = skeleton[j].parent_index
        for k in path:
            reaches_root[k] = True
