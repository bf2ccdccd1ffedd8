"""The grading cases: one module per assignment function, 100 points in all.

The points of each function are in ``kinlib/assignment/functions.py`` (the
one table of the assignment functions; the README's points table is written
from it), read here into ``POINTS`` and ``BONUS_POINTS`` (notebook 08,
counted apart from the 100).

A function's points are shared equally by its cases. Cases are fixed
(hand-made, the rigs in data/, and the course rigs when ../shared/course-data
is there) or drawn from a random generator seeded with ``seed`` (recorded in
every result). Expected values come from the reference at grading time.
"""
from __future__ import annotations

import importlib

import numpy as np

from kinlib.assignment import ALL_FUNCTION_NAMES, BONUS_FUNCTION_NAMES, FUNCTION_NAMES
from kinlib.assignment.functions import BY_NAME

from .common import Case, Reply, decode_reply

DEFAULT_SEED = 20261214
MODULES = {name: importlib.import_module(f"{__name__}.{name}") for name in ALL_FUNCTION_NAMES}
POINTS = {name: BY_NAME[name].points for name in FUNCTION_NAMES}
assert sum(POINTS.values()) == 100, POINTS
BONUS_POINTS = {name: BY_NAME[name].points for name in BONUS_FUNCTION_NAMES}


def cases_for(function: str, seed: int = DEFAULT_SEED) -> list[Case]:
    """The cases of one assignment function (bonus or not), with their points filled in."""
    rng = np.random.default_rng([seed, ALL_FUNCTION_NAMES.index(function)])
    cases = MODULES[function].cases(rng)
    total = sum(case.weight for case in cases)
    for case in cases:
        case.points = points_of(function) * case.weight / total
    return cases


def points_of(function: str) -> float:
    """The points of one assignment function (bonus or not)."""
    return POINTS[function] if function in POINTS else BONUS_POINTS[function]


def all_cases(seed: int = DEFAULT_SEED) -> dict[str, list[Case]]:
    """The assignment functions' cases (100 points; no bonus)."""
    return {name: cases_for(name, seed) for name in FUNCTION_NAMES}


def bonus_cases(seed: int = DEFAULT_SEED) -> dict[str, list[Case]]:
    """The bonus functions' cases (BONUS_POINTS, counted apart)."""
    return {name: cases_for(name, seed) for name in BONUS_FUNCTION_NAMES}


__all__ = ["Case", "Reply", "decode_reply", "cases_for", "all_cases", "bonus_cases", "points_of",
           "POINTS", "BONUS_POINTS", "DEFAULT_SEED"]
