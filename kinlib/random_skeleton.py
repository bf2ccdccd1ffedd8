"""Random skeletons and poses, for testing kinematics code.

A random skeleton looks like a course rig, only stranger: a forest of bones,
each child's rest tail on its parent's rest tip, some zero-length bones,
mixed joint limits and, by default, bones in a random order (a parent may
come after its child). Frames, angles and limits follow ``kinlib.conventions``.
Every function takes a ``numpy.random.Generator`` first, so a seed
reproduces everything::

    >>> import numpy as np
    >>> from kinlib.random_skeleton import random_skeleton, random_pose
    >>> rng = np.random.default_rng(0)
    >>> skeleton = random_skeleton(rng, 5)    # list of 5 Bone, all xzx zero
    >>> A = random_pose(rng, skeleton)        # (15,) degrees, within the limits
    >>> A.shape
    (15,)

One function per step: ``random_parents`` -> ``random_lengths`` -> ``random_rest_frames``
-> ``random_joint_limits`` -> ``random_weight_indices`` -> ``permute_bones``.
"""
from __future__ import annotations

import numpy as np

from .bone import Bone, Skeleton

# Kinds of joint that random_joint_limits draws from, with their probabilities.
JOINT_KINDS = ("free", "hinge", "fixed", "mixed")
JOINT_KIND_PROBABILITIES = (0.3, 0.25, 0.1, 0.35)


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly distributed random rotation.

    Parameters
    ----------
    rng : numpy.random.Generator

    Returns
    -------
    R : (3, 3) float ndarray
        Orthonormal with determinant +1 (to rounding, ~1e-16). Its first
        column, where it sends the x-axis, is a uniformly random direction.
    """
    # A unit quaternion with normally distributed components is uniform on
    # the 3-sphere, hence its rotation is uniform on SO(3).
    w, x, y, z = rng.standard_normal(4)
    norm = np.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def random_parents(rng: np.random.Generator, m: int, *,
                   root_probability: float = 0.15,
                   chain_probability: float = 0.5) -> np.ndarray:
    """Random parent pointers of a forest, listed parents first.

    Parameters
    ----------
    rng : numpy.random.Generator
    m : int
        Number of bones, ``>= 1``.
    root_probability : float
        Chance that a bone other than bone 0 is one more root.
    chain_probability : float
        Chance that a non-root bone hangs from the bone just before it
        (making long chains); otherwise its parent is any earlier bone
        (making branches).

    Returns
    -------
    parents : (m,) int ndarray
        ``parents[0] == -1`` (so there is at least one root) and
        ``-1 <= parents[i] < i``: no cycles, every parent before its children.
    """
    if m < 1:
        raise ValueError(f"random_parents: m must be >= 1, got {m}")
    parents = np.full(m, -1, dtype=int)
    for i in range(1, m):
        if rng.random() < root_probability:
            parents[i] = -1
        elif rng.random() < chain_probability:
            parents[i] = i - 1
        else:
            parents[i] = rng.integers(0, i)
    return parents


def random_lengths(rng: np.random.Generator, m: int, *,
                   length_range: tuple[float, float] = (0.2, 2.0),
                   zero_length_probability: float = 0.15) -> np.ndarray:
    """Random bone lengths, some of them zero (as in the course rigs).

    Parameters
    ----------
    rng : numpy.random.Generator
    m : int
        Number of bones.
    length_range : (float, float)
        Non-zero lengths are uniform in this interval.
    zero_length_probability : float
        Chance that a bone has length exactly 0.

    Returns
    -------
    lengths : (m,) float ndarray
        Every entry ``>= 0``.
    """
    lengths = rng.uniform(*length_range, size=m)
    lengths[rng.random(m) < zero_length_probability] = 0.0
    return lengths


def random_rest_frames(rng: np.random.Generator, parents: np.ndarray,
                       lengths: np.ndarray, *, root_spread: float = 1.0,
                       detached_probability: float = 0.0,
                       detached_offset: float = 0.5) -> np.ndarray:
    """Random rigid rest frames with every child's tail on its parent's tip.

    Parameters
    ----------
    rng : numpy.random.Generator
    parents : (m,) int array
        Parent pointers listed parents first (``parents[i] < i``), as from
        ``random_parents``.
    lengths : (m,) float array
    root_spread : float
        Roots' tails are uniform in the cube ``[-root_spread, root_spread]³``.
    detached_probability : float
        Chance that a child's tail is instead its parent's tip moved by a
        random offset of up to ``detached_offset`` per coordinate (like
        fingers on a palm). 0 by default: every tail is on its parent's tip.
    detached_offset : float

    Returns
    -------
    rest_T : (m, 4, 4) float ndarray
        ``rest_T[i]`` is rigid: its rotation (``random_rotation``) sends the
        canonical x-axis along bone ``i`` in a random direction with a random
        twist about it; its translation column, the rest tail, is exactly
        ``(rest_T[p] @ [lengths[p], 0, 0, 1])[:3]``, the rest tip of the
        parent ``p`` (unless detached).
    """
    m = len(parents)
    rest_T = np.zeros((m, 4, 4))
    for i in range(m):
        rest_T[i] = np.eye(4)
        rest_T[i, :3, :3] = random_rotation(rng)
        p = parents[i]
        if p == -1:
            tail = rng.uniform(-root_spread, root_spread, size=3)
        else:
            if not 0 <= p < i:
                raise ValueError(f"random_rest_frames: parents[{i}] = {p}; parents "
                                 "must be listed before their children")
            tail = (rest_T[p] @ [lengths[p], 0.0, 0.0, 1.0])[:3]
            if rng.random() < detached_probability:
                tail = tail + rng.uniform(-detached_offset, detached_offset, size=3)
        rest_T[i, :3, 3] = tail
    return rest_T


def random_joint_limits(rng: np.random.Generator, m: int) -> tuple[np.ndarray, np.ndarray]:
    """Random joint limits of the kinds the course rigs use, and a few more.

    Each bone draws one kind from ``JOINT_KINDS``:

    ``"free"``
        no limits: ``-inf`` .. ``+inf`` for all three angles;
    ``"hinge"``
        only the bend moves: ``[0, lo, 0]`` .. ``[0, hi, 0]`` with
        ``lo <= 0 < hi``, e.g. ``[0, 0, 0]`` .. ``[0, 120, 0]``;
    ``"fixed"``
        ``xzx_min == xzx_max`` (a bone that cannot move), at 0 or elsewhere;
    ``"mixed"``
        each angle on its own: free, a finite range, fixed, or limited on
        one side only (``-inf`` .. ``hi`` or ``lo`` .. ``+inf``).

    Parameters
    ----------
    rng : numpy.random.Generator
    m : int
        Number of bones.

    Returns
    -------
    xzx_min, xzx_max : (m, 3) float ndarrays
        Degrees, ``xzx_min <= xzx_max`` everywhere; finite values lie in
        ``[-180, 180]``.
    """
    lower = np.full((m, 3), -np.inf)
    upper = np.full((m, 3), np.inf)
    for i in range(m):
        kind = rng.choice(JOINT_KINDS, p=JOINT_KIND_PROBABILITIES)
        if kind == "hinge":
            lower[i] = upper[i] = 0.0
            lower[i, 1] = 0.0 if rng.random() < 0.5 else -rng.uniform(0, 90)
            upper[i, 1] = rng.uniform(30, 150)
        elif kind == "fixed":
            lower[i] = upper[i] = 0.0 if rng.random() < 0.5 else rng.uniform(-90, 90, size=3)
        elif kind == "mixed":
            for a in range(3):
                lo, hi = np.sort(rng.uniform(-180, 180, size=2))
                case = rng.integers(5)
                if case == 1:    # a finite range
                    lower[i, a], upper[i, a] = lo, hi
                elif case == 2:  # fixed
                    lower[i, a] = upper[i, a] = lo
                elif case == 3:  # limited from above only
                    upper[i, a] = hi
                elif case == 4:  # limited from below only
                    lower[i, a] = lo
                # case 0: free
    return lower, upper


def random_weight_indices(rng: np.random.Generator, m: int, *,
                          weighted_probability: float = 0.8) -> np.ndarray:
    """Random columns of the weights matrix, ``-1`` for unweighted bones.

    Parameters
    ----------
    rng : numpy.random.Generator
    m : int
        Number of bones.
    weighted_probability : float
        Chance that a bone has weights.

    Returns
    -------
    weight_index : (m,) int ndarray
        The weighted bones get the columns ``0 .. k-1`` (``k`` = how many
        are weighted) in a random order, one each; the others get ``-1``.
    """
    weight_index = np.full(m, -1, dtype=int)
    weighted = np.flatnonzero(rng.random(m) < weighted_probability)
    weight_index[weighted] = rng.permutation(len(weighted))
    return weight_index


def permute_bones(skeleton: Skeleton, order) -> list[Bone]:
    """The same skeleton with its bones listed in another order.

    Parameters
    ----------
    skeleton : list of m Bone
    order : (m,) array_like of int
        A permutation of ``0 .. m-1``: the new list is
        ``[skeleton[order[0]], skeleton[order[1]], ...]``.

    Returns
    -------
    list of m Bone
        Copies of the bones (``skeleton`` is unchanged) with ``parent_index``
        remapped to the new positions, so every bone keeps its parent. Per-
        bone results computed on it are those of ``skeleton`` permuted the
        same way: ``new_result[k] == old_result[order[k]]``.
    """
    order = np.asarray(order, dtype=int).reshape(-1)
    m = len(skeleton)
    if sorted(order.tolist()) != list(range(m)):
        raise ValueError(f"permute_bones: order {order.tolist()} is not a "
                         f"permutation of 0..{m - 1}")
    position = np.empty(m, dtype=int)
    position[order] = np.arange(m)  # old index -> new index
    bones = []
    for old in order:
        bone = skeleton[old].copy()
        if bone.parent_index != -1:
            bone.parent_index = int(position[bone.parent_index])
        bones.append(bone)
    return bones


def random_skeleton(rng: np.random.Generator, m: int, *, shuffle: bool = True,
                    limits: bool = True, root_probability: float = 0.15,
                    chain_probability: float = 0.5,
                    length_range: tuple[float, float] = (0.2, 2.0),
                    zero_length_probability: float = 0.15,
                    detached_probability: float = 0.0,
                    weighted_probability: float = 0.8) -> list[Bone]:
    """A random skeleton of ``m`` bones, at rest (all ``xzx`` zero).

    Parameters
    ----------
    rng : numpy.random.Generator
        Or an int seed (anything ``numpy.random.default_rng`` accepts).
    m : int
        Number of bones, ``>= 1``.
    shuffle : bool
        List the bones in a random order (``parent_index`` remapped), so a
        parent may come after its child. If False, parents come first.
    limits : bool
        Draw joint limits with ``random_joint_limits``; if False, every limit
        is ``-inf`` / ``+inf``.
    root_probability, chain_probability : float
        Shape of the forest, see ``random_parents``.
    length_range : (float, float)
        Range of the non-zero lengths, see ``random_lengths``.
    zero_length_probability : float
        See ``random_lengths``.
    detached_probability : float
        See ``random_rest_frames``; 0 (every tail on its parent's tip) by default.
    weighted_probability : float
        See ``random_weight_indices``.

    Returns
    -------
    list of m Bone
        A valid skeleton (``kinlib.validate_skeleton`` accepts it, with
        ``weight_columns`` = the number of bones with ``weight_index >= 0``).
    """
    rng = np.random.default_rng(rng)
    parents = random_parents(rng, m, root_probability=root_probability,
                             chain_probability=chain_probability)
    lengths = random_lengths(rng, m, length_range=length_range,
                             zero_length_probability=zero_length_probability)
    rest_T = random_rest_frames(rng, parents, lengths,
                                detached_probability=detached_probability)
    if limits:
        lower, upper = random_joint_limits(rng, m)
    else:
        lower, upper = np.full((m, 3), -np.inf), np.full((m, 3), np.inf)
    weight_index = random_weight_indices(rng, m, weighted_probability=weighted_probability)
    skeleton = [Bone(parent_index=parents[i], weight_index=weight_index[i],
                     rest_T=rest_T[i], length=lengths[i],
                     xzx_min=lower[i], xzx_max=upper[i]) for i in range(m)]
    if shuffle:
        skeleton = permute_bones(skeleton, rng.permutation(m))
    return skeleton


def random_pose(rng: np.random.Generator, skeleton: Skeleton,
                within_limits: bool = True, *,
                boundary_probability: float = 0.1) -> np.ndarray:
    """Random angles for every bone of a skeleton.

    Parameters
    ----------
    rng : numpy.random.Generator
    skeleton : list of m Bone
    within_limits : bool
        If True, each angle is uniform between its limits, where an infinite
        limit is replaced by ``∓180`` (widened if need be to reach the other,
        finite limit); a fixed joint gets its fixed value. If False, every
        angle is uniform in ``[-180, 180]``, ignoring the limits.
    boundary_probability : float
        With ``within_limits``, the chance that an angle with a finite limit
        sits exactly on it (a pose on the boundary of the limits).

    Returns
    -------
    A : (3m,) float ndarray
        Degrees, ``[θ11, θ12, θ13, θ21, ...]`` in bone order, ready for
        ``copy_skeleton_at(skeleton, A)``.
    """
    m = len(skeleton)
    if not within_limits:
        return rng.uniform(-180, 180, size=3 * m)
    lower = np.concatenate([bone.xzx_min for bone in skeleton]) if m else np.zeros(0)
    upper = np.concatenate([bone.xzx_max for bone in skeleton]) if m else np.zeros(0)
    low = np.where(np.isfinite(lower), lower, np.minimum(-180.0, upper))
    high = np.where(np.isfinite(upper), upper, np.maximum(180.0, low))
    A = rng.uniform(low, high)
    for a in range(3 * m):
        if rng.random() < boundary_probability:
            bounds = [v for v in (lower[a], upper[a]) if np.isfinite(v)]
            if bounds:
                A[a] = bounds[rng.integers(len(bounds))]
    return A
