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


# What each function's specification builds on (directly, or through the
# functions it builds on). While a function is graded, the sandboxed child may
# call the reference of exactly these and of nothing else: a function that
# builds on the one graded would answer for it (``transformed_tips`` of a
# skeleton given unrotated child bones returns every bone's transform, so it
# would grade ``forward_kinematics`` without one line of it written). A call to
# any other assignment function runs the student's own. The table is checked
# against the reference modules' imports by ``tests/test_hostile_oracle.py``.
BUILDS_ON = {
    "euler_angles_to_transform": (),
    "forward_kinematics": ("euler_angles_to_transform",),
    "transformed_tips": ("forward_kinematics", "euler_angles_to_transform"),
    "catmull_rom_interpolation": (),
    "linear_blend_skinning": (),
    "copy_skeleton_at": (),
    "kinematics_jacobian": ("transformed_tips", "copy_skeleton_at",
                            "forward_kinematics", "euler_angles_to_transform"),
    "end_effectors_objective_and_gradient": ("transformed_tips", "kinematics_jacobian",
                                             "copy_skeleton_at", "forward_kinematics",
                                             "euler_angles_to_transform"),
    "line_search": (),
    "projected_gradient_descent": ("line_search",),
    "gauss_newton_step": (),
    "levenberg_marquardt_step": (),
}


def served_while_grading(name: str) -> dict:
    """``{function name: reference}`` the child may call while ``name`` is graded (``BUILDS_ON``).

    ``kinematics_jacobian`` is served as ``_served_jacobian.kinematics_jacobian``:
    the reference's numbers bit for bit, without recomputing the bones a
    perturbed angle does not move.
    """
    import sys

    from ._served_jacobian import kinematics_jacobian as served_jacobian
    module = sys.modules[__name__]
    served = {other: getattr(module, other) for other in BUILDS_ON[name]}
    if "kinematics_jacobian" in served:
        served["kinematics_jacobian"] = served_jacobian
    return served
