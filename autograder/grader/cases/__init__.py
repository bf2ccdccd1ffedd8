"""The grading cases: one module per assignment function, 100 points in all.

| function | points |
|---|---|
| euler_angles_to_transform | 8 |
| forward_kinematics | 12 |
| transformed_tips | 8 |
| catmull_rom_interpolation | 12 |
| linear_blend_skinning | 10 |
| copy_skeleton_at | 6 |
| end_effectors_objective_and_gradient | 10 |
| kinematics_jacobian | 10 |
| line_search | 12 |
| projected_gradient_descent | 12 |

BONUS (notebook 08, counted apart from the 100): gauss_newton_step 4,
levenberg_marquardt_step 6.

A function's points are shared equally by its cases. Cases are fixed
(hand-made, the rigs in data/, and the course rigs when ../shared/course-data
is there) or drawn from a random generator seeded with ``seed`` (recorded in
every result). Expected values come from the reference at grading time.
"""
from __future__ import annotations

import importlib

import numpy as np

from kinlib.assignment import ALL_FUNCTION_NAMES, BONUS_FUNCTION_NAMES, FUNCTION_NAMES

from .common import Case, Reply, decode_reply

DEFAULT_SEED = 20261214
MODULES = {name: importlib.import_module(f"{__name__}.{name}") for name in ALL_FUNCTION_NAMES}
POINTS = {name: MODULES[name].POINTS for name in FUNCTION_NAMES}
assert sum(POINTS.values()) == 100, POINTS
BONUS_POINTS = {name: MODULES[name].POINTS for name in BONUS_FUNCTION_NAMES}


def cases_for(function: str, seed: int = DEFAULT_SEED) -> list[Case]:
    """The cases of one function (one of the ten or a bonus one), with their points filled in."""
    rng = np.random.default_rng([seed, ALL_FUNCTION_NAMES.index(function)])
    cases = MODULES[function].cases(rng)
    total = sum(case.weight for case in cases)
    for case in cases:
        case.points = points_of(function) * case.weight / total
    return cases


def points_of(function: str) -> float:
    """The points of one of the ten functions, or of a bonus function."""
    return POINTS[function] if function in POINTS else BONUS_POINTS[function]


def all_cases(seed: int = DEFAULT_SEED) -> dict[str, list[Case]]:
    """The ten functions' cases (100 points)."""
    return {name: cases_for(name, seed) for name in FUNCTION_NAMES}


def bonus_cases(seed: int = DEFAULT_SEED) -> dict[str, list[Case]]:
    """The bonus functions' cases (BONUS_POINTS, counted apart)."""
    return {name: cases_for(name, seed) for name in BONUS_FUNCTION_NAMES}


__all__ = ["Case", "Reply", "decode_reply", "cases_for", "all_cases", "bonus_cases", "points_of",
           "POINTS", "BONUS_POINTS", "DEFAULT_SEED"]
