"""Small energies with known answers, for trying out line search and descent.

They are callables (like the ``f``, ``grad_f`` and ``proj_z`` of inverse
kinematics) that can also describe themselves as plain data, so that the
workbook's checks and the grader can rebuild the very same functions.
"""
from __future__ import annotations

import numpy as np


class Quadratic:
    """``f(z) = Σ_i w_i (z_i - a_i)²``; minimum at ``a`` (weights ``w > 0``)."""

    def __init__(self, a, weights=None):
        self.a = np.asarray(a, dtype=float)
        self.weights = np.ones_like(self.a) if weights is None else np.asarray(weights, dtype=float)

    def __call__(self, z) -> float:
        return float(np.sum(self.weights * (np.asarray(z, dtype=float) - self.a) ** 2))

    def gradient(self, z) -> np.ndarray:
        """``∂f/∂z = 2 w (z - a)``."""
        return 2 * self.weights * (np.asarray(z, dtype=float) - self.a)

    def describe(self) -> dict:
        return {"quadratic": {"a": self.a.tolist(), "weights": self.weights.tolist()}}


class Box:
    """Projection onto ``lower <= z <= upper`` (entry by entry; a new array)."""

    def __init__(self, lower, upper):
        self.lower = np.asarray(lower, dtype=float)
        self.upper = np.asarray(upper, dtype=float)

    def __call__(self, z) -> np.ndarray:
        return np.clip(np.asarray(z, dtype=float), self.lower, self.upper)

    def describe(self) -> dict:
        return {"box": {"lower": self.lower.tolist(), "upper": self.upper.tolist()}}


def rebuild(description: dict):
    """The callable a ``describe()`` came from (``{"gradient": ...}`` for ∂f)."""
    kind, fields = next(iter(description.items()))
    if kind == "quadratic":
        return Quadratic(fields["a"], fields["weights"])
    if kind == "gradient":
        return rebuild(fields).gradient
    if kind == "box":
        return Box(fields["lower"], fields["upper"])
    raise ValueError(f"rebuild: unknown description {kind!r}")
