"""The reference solutions of the ten assignment functions, one module each.

Their specifications are the docstrings of the student stubs in
``kinlib.assignment`` (copied onto these functions, so ``help`` shows them).
The bonus steps of notebook 08 (gauss_newton_step, levenberg_marquardt_step)
are here too; ``autograder.lab.solvers`` uses them. This package never goes to
students.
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

__all__ = [
    "euler_angles_to_transform", "forward_kinematics", "transformed_tips",
    "catmull_rom_interpolation", "linear_blend_skinning", "copy_skeleton_at",
    "end_effectors_objective_and_gradient", "kinematics_jacobian",
    "line_search", "projected_gradient_descent",
]   # the ten; the two bonus steps are imported above but not listed
