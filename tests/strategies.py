"""Hypothesis strategies for kinematics tests, built on kinlib.random_skeleton.

Skeletons are drawn as a seed and a bone count and then built by
``random_skeleton``; a failing example prints as the call that rebuilds it,
e.g. ``random_skeleton(np.random.default_rng(1234), 5, shuffle=True)``.
The case carries on a generator seeded from the same seed, for poses,
targets and weights, so one seed reproduces the whole example.
"""
from __future__ import annotations

import os

import numpy as np
from hypothesis import settings, strategies as st

from kinlib.random_skeleton import random_pose, random_skeleton

# Example counts: all of tests/reference/test_*.py together stay well under
# a minute. QUICK for cheap properties, SLOW for those that run forward
# kinematics hundreds of times per example (Jacobians, line searches, IK).
# PROPERTY_EXAMPLES_SCALE=20 (say) in the environment makes a thorough run.
_SCALE = float(os.environ.get("PROPERTY_EXAMPLES_SCALE", "1"))
QUICK = settings(max_examples=max(1, round(60 * _SCALE)), deadline=None)
SLOW = settings(max_examples=max(1, round(25 * _SCALE)), deadline=None)

seeds = st.integers(min_value=0, max_value=2**32 - 1)


class SkeletonCase:
    """A drawn skeleton, how to rebuild it, and a generator for the rest.

    Attributes
    ----------
    seed, m, options
        ``random_skeleton(np.random.default_rng(seed), m, **options)`` rebuilds it.
    skeleton : list of m Bone
    rng : numpy.random.Generator
        The generator after building the skeleton: draw poses, targets and
        weights from it, so the seed reproduces them too.
    """

    def __init__(self, seed: int, m: int, options: dict):
        self.seed, self.m, self.options = seed, m, dict(options)
        self.rng = np.random.default_rng(seed)
        self.skeleton = random_skeleton(self.rng, m, **self.options)

    def pose(self, within_limits: bool = True) -> np.ndarray:
        """``random_pose`` of this skeleton, (3m,) degrees."""
        return random_pose(self.rng, self.skeleton, within_limits)

    def bones(self, k: int) -> np.ndarray:
        """``k`` random bone indices (repeats possible), (k,) int."""
        return self.rng.integers(0, self.m, size=k)

    def __repr__(self):
        options = "".join(f", {key}={value!r}" for key, value in self.options.items())
        return (f"SkeletonCase(seed={self.seed}, m={self.m}): random_skeleton("
                f"np.random.default_rng({self.seed}), {self.m}{options})")

    def _repr_pretty_(self, printer, cycle):  # how Hypothesis prints a failing case
        printer.text(repr(self))


def skeleton_cases(min_bones: int = 1, max_bones: int = 8, **options):
    """Strategy: a SkeletonCase of ``min_bones .. max_bones`` bones.

    ``options`` go to ``random_skeleton`` (default: shuffled, with limits).
    """
    options.setdefault("shuffle", True)

    @st.composite
    def case(draw):
        seed = draw(seeds)
        m = draw(st.integers(min_bones, max_bones))
        return SkeletonCase(seed, m, options)

    return case()


# Angles in degrees, well beyond one turn.
angles = st.floats(min_value=-720, max_value=720, allow_nan=False)
angle_triples = st.tuples(angles, angles, angles).map(np.array)


@st.composite
def keyframe_lists(draw, min_keys: int = 1, max_keys: int = 6):
    """Strategy: keyframes ``[(t_i, p_i), ...]`` at strictly increasing,
    non-uniformly spaced times; ``p_i`` are (3,) arrays of degrees."""
    k = draw(st.integers(min_keys, max_keys))
    start = draw(st.floats(-10, 10))
    gaps = draw(st.lists(st.floats(0.05, 3.0), min_size=max(k - 1, 0),
                         max_size=max(k - 1, 0)))
    times = start + np.concatenate([[0.0], np.cumsum(gaps)])[:k]
    values = draw(st.lists(angle_triples.map(lambda p: p / 4), min_size=k, max_size=k))
    return [(float(t), p) for t, p in zip(times, values)]
