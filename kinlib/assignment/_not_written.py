"""The error every assignment stub raises until a student writes it."""

NOTEBOOKS = {
    "euler_angles_to_transform": "02-bones-and-euler-angles.ipynb",
    "forward_kinematics": "03-forward-kinematics.ipynb",
    "transformed_tips": "03-forward-kinematics.ipynb",
    "catmull_rom_interpolation": "04-keyframes.ipynb",
    "linear_blend_skinning": "05-skinning.ipynb",
    "copy_skeleton_at": "06-ik-energy-and-jacobian.ipynb",
    "end_effectors_objective_and_gradient": "06-ik-energy-and-jacobian.ipynb",
    "kinematics_jacobian": "06-ik-energy-and-jacobian.ipynb",
    "line_search": "07-ik-solver.ipynb",
    "projected_gradient_descent": "07-ik-solver.ipynb",
}
BONUS_NOTEBOOKS = {   # released into notebooks/bonus/, nbgrader's second assignment
    "gauss_newton_step": "bonus/08-beyond-gradient-descent.ipynb",
    "levenberg_marquardt_step": "bonus/08-beyond-gradient-descent.ipynb",
}


def message(name: str) -> str:
    """What an unwritten ``name`` says: which notebook it is filled in in."""
    notebook = {**NOTEBOOKS, **BONUS_NOTEBOOKS}[name]
    return f"{name} is not written yet: fill it in in notebooks/{notebook}"


def not_written(name: str):
    """Raise NotImplementedError saying which notebook implements ``name``."""
    raise NotImplementedError(message(name))
