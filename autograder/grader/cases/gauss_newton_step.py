"""Cases for the bonus gauss_newton_step: tall, wide and rank-deficient Jacobians.

The wide and rank-deficient ones make the normal equations singular: only a
least-norm solution (lstsq, pinv, a QR/SVD of one's own) passes them. The matrices
have known singular values (0.2 to 3, condition ≤ 15) and exact zero columns for rank
deficiency, so every sound method agrees to ~1e-13 · scale; the tolerance 1e-8 · scale
is far above that and far below any wrong step.

Branches of the spec (kinlib/assignment/gauss_newton_step.py), the wrong
neighbour most likely next to each, and the case that separates them:

| branch | plausible wrong neighbour | separated by |
|---|---|---|
| square, invertible J: -J⁻¹ r | +J⁻¹ r (sign), -J⁻ᵀ r | square, lamp |
| tall J: least squares | solve() on a non-square J, (JJᵀ)⁻¹ | tall |
| wide J: least norm | normal equations (singular), any other solution | wide |
| rank deficient: least norm | a regularised or arbitrary solution | zero-columns, tall-rank-deficient |
| r of the wrong length: ValueError | numpy's own error, or broadcasting | r-wrong-length |
| J not 2-D: ValueError | numpy's LinAlgError (not naming J) | J-not-2d |
"""
import numpy as np

from autograder import reference
from autograder.reference.analytic_jacobian import analytic_jacobian

from .common import Case, bundled, close_to, posed, raises, random_pose, scale_of

# The rule: autograder/grader/cases/common.py, "tolerances"; s is the step's own
# scale (the docstring above argues the value).
RELATIVE_TOLERANCE = {"dz": 1e-8}


def conditioned(rng, rows, columns, zero_columns=()):
    """A (rows, columns) matrix with singular values in [0.2, 3]; some columns exactly 0."""
    live = [c for c in range(columns) if c not in zero_columns]
    k = min(rows, len(live))
    U = np.linalg.qr(rng.normal(size=(rows, rows)))[0][:, :k]
    V = np.linalg.qr(rng.normal(size=(len(live), len(live))))[0][:, :k]
    J = np.zeros((rows, columns))
    J[:, live] = U @ np.diag(rng.uniform(0.2, 3.0, size=k)) @ V.T
    return J


def _label(index):
    return f"dz entry {int(index[0])} (bone {int(index[0]) // 3}, θ{int(index[0]) % 3 + 1})"


def _case(name, J, r, note, visible=True):
    expected = reference.gauss_newton_step(J, r)
    return Case(id=f"gauss_newton_step/{name}", function="gauss_newton_step", args=(J, r),
                note=note, visible=visible,
                check=close_to(expected, RELATIVE_TOLERANCE["dz"] * scale_of(expected), _label))


def cases(rng):
    lamp = bundled("desk-lamp")
    pose = posed(lamp.skeleton, random_pose(rng, lamp.skeleton))
    b = lamp.ik_constraints
    lamp_J = analytic_jacobian(pose, b)
    lamp_r = reference.transformed_tips(pose, b) - reference.transformed_tips(lamp.skeleton, b)
    return [
        _case("square", conditioned(rng, 6, 6), rng.normal(size=6),
              "square and invertible: dz = -J⁻¹ r"),
        _case("tall", conditioned(rng, 9, 4), rng.normal(size=9),
              "more rows than angles: the least-squares step"),
        _case("wide", conditioned(rng, 3, 12), rng.normal(size=3),
              "one effector, 12 angles: the least-norm step (JᵀJ is singular)"),
        _case("lamp", lamp_J, lamp_r, "the lamp's Jacobian at a random pose, back to rest"),
        _case("zero-columns", conditioned(rng, 6, 9, zero_columns=(2, 5, 8)), rng.normal(size=6),
              "angles that do not move the tips get no step", visible=False),
        _case("tall-rank-deficient", conditioned(rng, 9, 6, zero_columns=(0, 3)),
              rng.normal(size=9), "tall but rank deficient", visible=False),
        Case(id="gauss_newton_step/r-wrong-length", function="gauss_newton_step",
             args=(np.eye(3), np.zeros(4)), check=raises("ValueError"),
             note="r with 4 entries for a J with 3 rows raises ValueError"),
        Case(id="gauss_newton_step/J-not-2d", function="gauss_newton_step",
             args=(np.ones(3), np.ones(3)), check=raises("ValueError"), visible=False,
             note="a 1-D J raises ValueError (numpy's own LinAlgError does not name J)"),
    ]
