"""Cases for the bonus levenberg_marquardt_step: damping, wide and rank-deficient J.

JᵀJ + λI has condition ≤ (9 + λ)/λ; with λ ≥ 1e-3 that is ≤ 1e4, so the
normal equations solved directly (np.linalg.solve) agree with the reference's
stacked least squares to ~1e-12 · scale: both pass within 1e-8 · scale.
Forgetting the transpose, damping λ·diag(JᵀJ) (Marquardt's scaling, not what
is asked) or a sign error fail by O(1).

Branches of the spec (kinlib/assignment/levenberg_marquardt_step.py), the
wrong neighbour most likely next to each, and the case that separates them:

| branch | plausible wrong neighbour | separated by |
|---|---|---|
| (JᵀJ + λI) dz = -Jᵀr | λ² or √λ for λ, +Jᵀr, J Jᵀ | tall-small-damping, wide, large-damping |
| λI, not λ·diag(JᵀJ) | Marquardt's scaling | uneven-columns |
| wide or rank-deficient J | (λ > 0 makes it solvable either way) | wide, zero-columns |
| damping not > 0: ValueError | ``>= 0`` accepted | zero-damping |
| damping not finite: ValueError | only the sign checked | infinite-damping |
| r of the wrong length, J not 2-D: ValueError | numpy's own errors | r-wrong-length, J-not-2d |
"""
import numpy as np

from autograder import reference

from .common import Case, close_to, raises, scale_of
from .gauss_newton_step import conditioned

# The rule: autograder/grader/cases/common.py, "tolerances"; s is the step's own
# scale (the docstring above argues the value).
RELATIVE_TOLERANCE = {"dz": 1e-8}


def _label(index):
    return f"dz entry {int(index[0])} (bone {int(index[0]) // 3}, θ{int(index[0]) % 3 + 1})"


def _case(name, J, r, damping, note, visible=True):
    expected = reference.levenberg_marquardt_step(J, r, damping)
    return Case(id=f"levenberg_marquardt_step/{name}", function="levenberg_marquardt_step",
                args=(J, r, damping), note=note, visible=visible,
                check=close_to(expected, RELATIVE_TOLERANCE["dz"] * scale_of(expected), _label))


def cases(rng):
    return [
        _case("tall-small-damping", conditioned(rng, 9, 6), rng.normal(size=9), 1e-3,
              "tiny λ: close to the Gauss-Newton step"),
        _case("wide", conditioned(rng, 3, 12), rng.normal(size=3), 0.5,
              "one effector, 12 angles, λ = 0.5"),
        _case("large-damping", conditioned(rng, 6, 6), rng.normal(size=6), 1e4,
              "huge λ: a short step along -Jᵀr"),
        _case("zero-columns", conditioned(rng, 6, 9, zero_columns=(1, 4)), rng.normal(size=6), 0.1,
              "angles that do not move the tips get no step", visible=False),
        _case("uneven-columns", conditioned(rng, 6, 6) * np.array([1, 1, 1, 5, 0.2, 1.0]),
              rng.normal(size=6), 0.3, "columns of different size (λI, not λ·diag(JᵀJ))",
              visible=False),
        Case(id="levenberg_marquardt_step/zero-damping", function="levenberg_marquardt_step",
             args=(np.eye(3), np.ones(3), 0.0), check=raises("ValueError"),
             note="damping 0 raises ValueError"),
        Case(id="levenberg_marquardt_step/r-wrong-length", function="levenberg_marquardt_step",
             args=(np.eye(3), np.zeros(2), 1.0), check=raises("ValueError"), visible=False,
             note="r with 2 entries for a J with 3 rows raises ValueError"),
        Case(id="levenberg_marquardt_step/infinite-damping", function="levenberg_marquardt_step",
             args=(np.eye(3), np.ones(3), np.inf), check=raises("ValueError"), visible=False,
             note="damping = inf (not finite) raises ValueError"),
        Case(id="levenberg_marquardt_step/J-not-2d", function="levenberg_marquardt_step",
             args=(np.ones(3), np.ones(3), 1.0), check=raises("ValueError"), visible=False,
             note="a 1-D J raises ValueError"),
    ]
