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

A function's points are shared equally by its cases. Cases are fixed
(hand-made, the rigs in data/, and the course rigs when ../shared/course-data
is there) or drawn from a random generator seeded with ``seed`` (recorded in
every result). Expected values come from the reference at grading time.
"""
from __future__ import annotations

import importlib

import numpy as np

from kinlib.assignment import FUNCTION_NAMES

from .common import Case, Reply, decode_reply

DEFAULT_SEED = 20261214
MODULES = {name: importlib.import_module(f"{__name__}.{name}") for name in FUNCTION_NAMES}
POINTS = {name: module.POINTS for name, module in MODULES.items()}
assert sum(POINTS.values()) == 100, POINTS


def cases_for(function: str, seed: int = DEFAULT_SEED) -> list[Case]:
    """The cases of one function, with their points filled in."""
    rng = np.random.default_rng([seed, FUNCTION_NAMES.index(function)])
    cases = MODULES[function].cases(rng)
    total = sum(case.weight for case in cases)
    for case in cases:
        case.points = POINTS[function] * case.weight / total
    return cases


def all_cases(seed: int = DEFAULT_SEED) -> dict[str, list[Case]]:
    return {name: cases_for(name, seed) for name in FUNCTION_NAMES}


__all__ = ["Case", "Reply", "decode_reply", "cases_for", "all_cases", "POINTS", "DEFAULT_SEED"]
