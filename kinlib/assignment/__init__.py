"""The ten assignment functions: specifications and stubs.

Each function lives in its own file, named after it; its docstring is its
full specification, shared word for word with the reference solution the
grader holds. The bodies raise NotImplementedError naming the notebook in
which a student writes them.
"""
from .catmull_rom_interpolation import catmull_rom_interpolation
from .copy_skeleton_at import copy_skeleton_at
from .end_effectors_objective_and_gradient import end_effectors_objective_and_gradient
from .euler_angles_to_transform import euler_angles_to_transform
from .forward_kinematics import forward_kinematics
from .kinematics_jacobian import kinematics_jacobian
from .line_search import line_search
from .linear_blend_skinning import linear_blend_skinning
from .projected_gradient_descent import projected_gradient_descent
from .transformed_tips import transformed_tips

# In the order a student meets them.
FUNCTION_NAMES = (
    "euler_angles_to_transform", "forward_kinematics", "transformed_tips",
    "catmull_rom_interpolation", "linear_blend_skinning", "copy_skeleton_at",
    "end_effectors_objective_and_gradient", "kinematics_jacobian",
    "line_search", "projected_gradient_descent",
)
