"""Rig: a mesh, its skeleton, skinning weights, an animation and IK effectors."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .bone import Skeleton

# One keyframe: (time in seconds, xzx angles in degrees as a (3,) array).
Keyframe = tuple[float, np.ndarray]


@dataclass(eq=False)
class Rig:
    """Everything a rig file describes.

    Attributes
    ----------
    V : (n, 3) float array
        Rest positions of the mesh vertices.
    F : (f, 3) int array
        Triangles, indices into ``V``.
    skeleton : list of Bone
    W : (n, k) float array or None
        Skinning weights; column ``bone.weight_index`` belongs to ``bone``.
        ``None`` when the rig has no weights.
    fk_anim : list of lists of Keyframe
        One list per bone (empty for bones that are not animated), sorted by
        increasing time.
    ik_constraints : (c,) int array
        Bones whose tips are the end effectors of inverse kinematics.
    name : str
        A short name, by default the file's stem.
    """

    V: np.ndarray
    F: np.ndarray
    skeleton: Skeleton
    W: np.ndarray | None = None
    fk_anim: list = field(default_factory=list)
    ik_constraints: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    name: str = "rig"
    path: Path | None = None

    def __post_init__(self):
        if not self.fk_anim:
            self.fk_anim = [[] for _ in self.skeleton]
        self.ik_constraints = np.asarray(self.ik_constraints, dtype=np.int64).reshape(-1)

    @property
    def duration(self) -> float:
        """Time of the last keyframe of any bone (0 if nothing is animated)."""
        return max((keys[-1][0] for keys in self.fk_anim if keys), default=0.0)
