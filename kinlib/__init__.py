"""kinlib: what students get — the data model, rig files and the assignment stubs.

Conventions (frames, angles, stacking) are stated once, in ``kinlib.conventions``.
The reference solutions are not here: they stay with the TAs in ``autograder``.
"""
from . import assignment, conventions
from .bone import Bone, Skeleton, children, topological_order
from .dmat import read_dmat, write_dmat
from .mesh_io import read_mesh, write_mesh
from .read_rig import read_rig
from .rig import Keyframe, Rig
from .rig_error import RigError
from .validate_skeleton import validate_skeleton
from .write_rig import write_rig
from .plot_skeleton import plot_skeleton, rest_tails_and_tips
from .bundled_rigs import BUNDLED_RIGS, bundled_rig
from .ik_scenes import ik_scene_report, ik_scenes

__all__ = [
    "Bone", "Skeleton", "children", "topological_order", "Rig", "Keyframe",
    "RigError", "validate_skeleton", "read_rig", "write_rig", "read_dmat",
    "write_dmat", "read_mesh", "write_mesh", "assignment", "conventions",
    "plot_skeleton", "rest_tails_and_tips", "BUNDLED_RIGS", "bundled_rig",
]
