"""Bone and Skeleton: the data model (conventions in kinlib.conventions)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .rig_error import RigError


def _integer(value, name):
    if int(value) != value:  # int() alone would turn 1.5 into 1 silently
        raise RigError(f"Bone.{name}: expected an integer, got {value!r}")
    return int(value)


def _vector3(value, fill):
    if value is None:
        return np.full(3, fill, dtype=float)
    return np.array(value, dtype=float).reshape(3)


@dataclass(eq=False)
class Bone:
    """One bone of a skeleton.

    Attributes
    ----------
    parent_index : int
        Index of the parent bone in the skeleton list, ``-1`` for a root.
    weight_index : int
        Column of this bone in the weights matrix ``W``, ``-1`` if the bone
        has no weights (it then takes no part in skinning).
    rest_T : (4, 4) float array
        Rigid map from the canonical frame to the rest frame.
    length : float
        Distance from tail to tip, ``>= 0``.
    xzx : (3,) float array
        Pose angles in degrees, twist-bend-twist (see kinlib.conventions).
    xzx_min, xzx_max : (3,) float arrays
        Joint limits in degrees; default ``-inf`` / ``+inf`` (no limit).
    """

    parent_index: int = -1
    weight_index: int = -1
    rest_T: np.ndarray = field(default_factory=lambda: np.eye(4))
    length: float = 0.0
    xzx: np.ndarray = None
    xzx_min: np.ndarray = None
    xzx_max: np.ndarray = None

    def __post_init__(self):
        self.parent_index = _integer(self.parent_index, "parent_index")
        self.weight_index = _integer(self.weight_index, "weight_index")
        self.rest_T = np.array(self.rest_T, dtype=float).reshape(4, 4)
        self.length = float(self.length)
        self.xzx = _vector3(self.xzx, 0.0)
        self.xzx_min = _vector3(self.xzx_min, -np.inf)
        self.xzx_max = _vector3(self.xzx_max, np.inf)

    @classmethod
    def trusted(cls, parent_index: int, weight_index: int, rest_T: np.ndarray, length: float,
                xzx: np.ndarray, xzx_min: np.ndarray, xzx_max: np.ndarray) -> "Bone":
        """A Bone of fields already in the form ``__post_init__`` gives them, unchecked.

        Only for data the grader built itself, where the checks already ran
        once: the sandboxed child decoding a bone the grader sent
        (``autograder/grader/sandbox/fast_decode.py``). The caller promises
        ints for the indices, a float length, and float64 arrays of shapes
        (4, 4) and (3,) that nothing else holds. Everything else (a
        student's code above all, and whatever the child sends the grader)
        builds ``Bone(...)``, which checks and copies.
        """
        bone = object.__new__(cls)
        bone.parent_index, bone.weight_index = parent_index, weight_index
        bone.rest_T, bone.length = rest_T, length
        bone.xzx, bone.xzx_min, bone.xzx_max = xzx, xzx_min, xzx_max
        return bone

    def copy(self) -> "Bone":
        """A deep copy (no array is shared with this bone)."""
        return Bone(self.parent_index, self.weight_index, self.rest_T.copy(),
                    self.length, self.xzx.copy(), self.xzx_min.copy(),
                    self.xzx_max.copy())

    def __eq__(self, other):
        if not isinstance(other, Bone):
            return NotImplemented
        return (self.parent_index == other.parent_index
                and self.weight_index == other.weight_index
                and self.length == other.length
                and all(np.array_equal(getattr(self, name), getattr(other, name))
                        for name in ("rest_T", "xzx", "xzx_min", "xzx_max")))

    def __repr__(self):
        return (f"Bone(parent_index={self.parent_index}, "
                f"weight_index={self.weight_index}, length={self.length:g}, "
                f"xzx={self.xzx.tolist()})")


# A skeleton is a plain list of bones; bones refer to their parent by index.
Skeleton = list[Bone]


def children(skeleton: Skeleton) -> list[list[int]]:
    """``children(skeleton)[i]`` lists the bones whose parent is bone ``i``."""
    result = [[] for _ in skeleton]
    for i, bone in enumerate(skeleton):
        if 0 <= bone.parent_index < len(skeleton):
            result[bone.parent_index].append(i)
    return result


def topological_order(skeleton: Skeleton) -> list[int]:
    """Bone indices ordered so that every parent comes before its children.

    Raises
    ------
    RigError
        If a parent index is out of range or the parent pointers form a cycle.
    """
    m = len(skeleton)
    for i, bone in enumerate(skeleton):
        if not -1 <= bone.parent_index < m:
            raise RigError(f"skeleton[{i}].parent_index: {bone.parent_index} "
                           f"is not -1 or a bone index in 0..{m - 1}")
    kids = children(skeleton)
    order = [i for i, bone in enumerate(skeleton) if bone.parent_index == -1]
    for i in order:  # the list grows while we walk it: breadth first
        order.extend(kids[i])
    if len(order) < m:
        stuck = min(set(range(m)) - set(order))
        raise RigError(f"skeleton[{stuck}].parent_index: bone {stuck} is on a "
                       "cycle of parents (or below one) and reaches no root")
    return order
