"""The ten assignment functions: specifications and stubs.

Each function lives in its own file, named after it; its docstring is its
full specification, shared word for word with the reference solution the
grader holds. The bodies raise NotImplementedError naming the notebook in
which a student writes them.

Two bonus functions (notebook 08) come after the ten: graded by the same
grader, their points are counted apart from the ten's 100.
"""
from .catmull_rom_interpolation import catmull_rom_interpolation
from .copy_skeleton_at import copy_skeleton_at
from .end_effectors_objective_and_gradient import end_effectors_objective_and_gradient
from .euler_angles_to_transform import euler_angles_to_transform
from .forward_kinematics import forward_kinematics
from .gauss_newton_step import gauss_newton_step
from .kinematics_jacobian import kinematics_jacobian
from .levenberg_marquardt_step import levenberg_marquardt_step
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

# The bonus exercises of notebooks/bonus/08-beyond-gradient-descent.ipynb.
BONUS_FUNCTION_NAMES = ("gauss_newton_step", "levenberg_marquardt_step")
ALL_FUNCTION_NAMES = FUNCTION_NAMES + BONUS_FUNCTION_NAMES
