"""Cases for euler_angles_to_transform: single axes, orders, signs, large angles.

Branches of the spec (kinlib/assignment/euler_angles_to_transform.py), the wrong neighbour most
likely next to each, and the case that separates them:

| branch | plausible wrong neighbour | separated by |
|---|---|---|
| R = Rx(θ3) Rz(θ2) Rx(θ1) | the order reversed, Rx(θ1) Rz(θ2) Rx(θ3) | order-matters, bend-then-twist |
| bend about z | bend about y | bend-only |
| right-handed rotations | left-handed (sin with the other sign) | twist-only, second-twist-only, bend-only |
| degrees | radians | twist-only (and every case with an angle ≠ 0) |
| a 4x4 with [0 0 0 1] below | a 3x3 rotation | zero (the shape) |
| angles of any size | (a correct cos/sin is periodic; a lookup or clamp is not) | negative-and-large, more-than-a-turn |
"""
import numpy as np

from autograder import reference

from .common import Case, close_to
from .mistakes import euler_angles_to_transform_mistakes

# The rule: autograder/grader/cases/common.py, "tolerances". Entries are cosines and
# sines (size <= 1), so the scale is 1: rounding of an alternative but correct
# construction stays below 1e-15; 1e-12 leaves room and still fails any real
# mistake (the smallest one here, a 1e-7° angle in radians, differs by 1e-9).
RELATIVE_TOLERANCE = {"transform": 1e-12}

FIXED = {
    "zero": [0, 0, 0],
    "twist-only": [90, 0, 0],
    "bend-only": [0, 90, 0],
    "second-twist-only": [0, 0, 90],
    "order-matters": [30, 45, 60],
    "negative-and-large": [-120, 200, 75],
    "more-than-a-turn": [400, -370, 725],
    "bend-then-twist": [0, 30, -90],
}


def label(index):
    return f"row {index[0]}, column {index[1]}"


def cases(rng):
    result = []
    draws = {f"random-{k}": rng.uniform(-180, 180, size=3) for k in range(4)}
    for name, xzx in {**FIXED, **draws}.items():
        xzx = np.asarray(xzx, dtype=float)
        result.append(Case(
            id=f"euler_angles_to_transform/{name}", function="euler_angles_to_transform",
            args=(xzx,), check=close_to(reference.euler_angles_to_transform(xzx),
                                        RELATIVE_TOLERANCE["transform"], label,
                                        mistakes=euler_angles_to_transform_mistakes),
            visible=not name.startswith("random"), note=f"xzx = {np.round(xzx, 6).tolist()} degrees"))
    return result
