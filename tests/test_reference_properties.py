"""Properties of the reference solutions, on random skeletons.

Each test is named after the property it checks. Skeletons come from
``kinlib.random_skeleton`` through ``strategies``: random forests (often
several roots), bones in shuffled order (parents after children), zero-length
bones and a mix of joint limits. Whatever the tests compare against is built
here independently of the reference code (rotations by Rodrigues' formula,
forward kinematics by recursion with ``np.linalg.inv``, tips by the
definition), so a wrong reference cannot agree with itself.

Tolerances of finite-difference checks are derived, not guessed: see
``tip_rounding`` and ``jacobian_error_bound``.
"""
import math

import numpy as np
import pytest
from hypothesis import assume, given, strategies as st

from autograder import reference as R
from kinlib import Bone, validate_skeleton
from kinlib.assignment.kinematics_jacobian import H as JACOBIAN_STEP
from kinlib.assignment.line_search import MAX_HALVINGS
from kinlib.random_skeleton import permute_bones, random_rotation, random_skeleton
from strategies import (QUICK, SLOW, SkeletonCase, angle_triples, keyframe_lists, seeds,
                        skeleton_cases)

EPS = np.finfo(float).eps
DEG = math.pi / 180  # radians per degree
X_AXIS, Y_AXIS, Z_AXIS = np.eye(3)


# ---------------------------------------------------------------------------
# Independent oracles and helpers
# ---------------------------------------------------------------------------

def rodrigues(axis, degrees):
    """Rotation by ``degrees`` about ``axis``: I + sin φ K + (1 - cos φ) K²."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    phi = math.radians(degrees)
    return np.eye(3) + math.sin(phi) * K + (1 - math.cos(phi)) * K @ K


def rotation_xzx(xzx):
    """Rx(θ3) Rz(θ2) Rx(θ1) by Rodrigues' formula."""
    t1, t2, t3 = np.asarray(xzx, dtype=float)
    return rodrigues(X_AXIS, t3) @ rodrigues(Z_AXIS, t2) @ rodrigues(X_AXIS, t1)


def homogeneous(R3, t=(0, 0, 0)):
    T = np.eye(4)
    T[:3, :3] = R3
    T[:3, 3] = t
    return T


def posed(skeleton, A):
    """New bones with ``xzx = A[3i:3i+3]`` (not using copy_skeleton_at)."""
    A = np.asarray(A, dtype=float)
    return [Bone(b.parent_index, b.weight_index, b.rest_T, b.length,
                 A[3 * i:3 * i + 3], b.xzx_min, b.xzx_max)
            for i, b in enumerate(skeleton)]


def angles_of(skeleton):
    return np.concatenate([bone.xzx for bone in skeleton])


def limits_of(skeleton):
    return (np.concatenate([bone.xzx_min for bone in skeleton]),
            np.concatenate([bone.xzx_max for bone in skeleton]))


def fk_by_definition(skeleton):
    """T_i = T_parent @ rest_T_i @ E(xzx_i) @ inv(rest_T_i), by recursion."""
    memo = {}

    def T(i):
        if i not in memo:
            bone = skeleton[i]
            parent = np.eye(4) if bone.parent_index == -1 else T(bone.parent_index)
            memo[i] = (parent @ bone.rest_T @ homogeneous(rotation_xzx(bone.xzx))
                       @ np.linalg.inv(bone.rest_T))
        return memo[i]

    return np.array([T(i) for i in range(len(skeleton))]).reshape(len(skeleton), 4, 4)


def rest_tail(bone):
    return bone.rest_T[:3, 3]


def rest_tip(bone):
    return (bone.rest_T @ [bone.length, 0, 0, 1])[:3]


def apply(T, point):
    return T[:3, :3] @ point + T[:3, 3]


def descendants(skeleton, j):
    """Bone j and every bone below it."""
    below = {j}
    changed = True
    while changed:
        changed = False
        for i, bone in enumerate(skeleton):
            if i not in below and bone.parent_index in below:
                below.add(i)
                changed = True
    return below


def ancestors(skeleton, b):
    """Bone b and every bone above it."""
    above = []
    while b != -1:
        above.append(b)
        b = skeleton[b].parent_index
    return set(above)


def depth(skeleton):
    """Number of bones on the longest path from a root."""
    return max(len(ancestors(skeleton, i)) for i in range(len(skeleton)))


def deep_copy(skeleton):
    return [bone.copy() for bone in skeleton]


def assert_same_skeleton(actual, expected):
    assert len(actual) == len(expected)
    for i, (a, e) in enumerate(zip(actual, expected)):
        assert a == e, f"bone {i} changed: {a!r} != {e!r}"


def assert_rigid(T, atol=1e-12):
    R3 = T[:3, :3]
    np.testing.assert_allclose(R3.T @ R3, np.eye(3), rtol=0, atol=atol)
    assert abs(np.linalg.det(R3) - 1) < atol
    np.testing.assert_array_equal(T[3], [0, 0, 0, 1])


def random_rigid(rng, spread=3.0):
    return homogeneous(random_rotation(rng), rng.uniform(-spread, spread, 3))


def coordinate_scale(skeleton, T=None):
    """Largest coordinate magnitude met while posing (at least 1)."""
    T = fk_by_definition(skeleton) if T is None else T
    points = [rest_tail(b) for b in skeleton] + [rest_tip(b) for b in skeleton]
    points += [apply(T[i], rest_tip(b)) for i, b in enumerate(skeleton)]
    return max(1.0, max(np.max(np.abs(p)) for p in points))


# --- Error budget of computed tips ------------------------------------------
#
# Rounding. A pose tip is a product of 4 homogeneous 4x4 matrices per bone on
# its path from the root (T_parent, rest_T, E, inv(rest_T)) applied to a
# point. Rotation entries are <= 1 in magnitude and translations <= X (the
# coordinate scale), so each product adds an error of at most ~4 eps X per
# entry (sums of 4 products, gamma_4 ~ 4 eps); along a path of D bones that is
# ~(4D + 4) products. We allow twice that:
#
#     delta = 8 (4D + 4) eps X      (absolute error of one tip coordinate).
#
# Derivatives. As a function of one angle θ_j (degrees), with all others
# fixed, the tip x_b turns rigidly about a fixed axis through the pose tail
# p_j of bone j (T_j = A Rw(θ_j) B with A, B fixed; every descendant's T is
# T_j @ fixed). So x_b(θ) = p + Rot(θ·π/180)(x_b(0) - p) and
#
#     |d^k x_b / dθ_j^k| <= (π/180)^k r,   r = distance of x_b from the axis
#                                            <= |x_b - p_j| <= reach,
#
# with reach = max_j |x_b - p_j| (length per degree^k).

def tip_rounding(skeleton, scale):
    return 8 * (4 * depth(skeleton) + 4) * EPS * scale


def reach(skeleton, b):
    """max over bones j of |x_b - p_j| (pose tip of b, pose tail of j), >= 1e-3."""
    T = fk_by_definition(skeleton)
    tails = np.array([apply(T[j], rest_tail(bone)) for j, bone in enumerate(skeleton)])
    tips = [apply(T[i], rest_tip(skeleton[i])) for i in np.atleast_1d(b)]
    return max(1e-3, max(np.max(np.linalg.norm(tails - tip, axis=1)) for tip in tips))


def jacobian_error_bound(r, delta, h_central):
    """Bound on |J_reference - central difference| for one entry.

    Reference (forward differences, step H): truncation <= H/2 max|x''|
    <= H/2 (π/180)² r; rounding: two tips, each off by <= delta, divided by H:
    <= 2 delta / H.
    Test (central differences, step h): truncation <= h²/6 max|x'''|
    <= h²/6 (π/180)³ r; rounding <= 2 delta / (2h) = delta / h.
    The two are compared against each other, so their bounds add.
    """
    H = JACOBIAN_STEP
    reference = H / 2 * DEG**2 * r + 2 * delta / H
    central = h_central**2 / 6 * DEG**3 * r + delta / h_central
    return reference + central


def central_difference(function, a, h):
    """(function(a + h e_j) - function(a - h e_j)) / 2h for every j, as columns."""
    columns = []
    for j in range(a.size):
        e = np.zeros_like(a)
        e[j] = h
        columns.append((np.asarray(function(a + e)) - np.asarray(function(a - e))) / (2 * h))
    return np.array(columns).T


def effectors_and_targets(case, k_max=3):
    k = int(case.rng.integers(1, k_max + 1))
    b = case.bones(k)
    targets = case.rng.uniform(-3, 3, size=3 * k)
    return b, targets


# ---------------------------------------------------------------------------
# The generator itself: the properties below rely on what it promises
# ---------------------------------------------------------------------------

@QUICK
@given(skeleton_cases(1, 10, detached_probability=0.0))
def test_random_skeleton_is_valid_with_every_tail_on_its_parents_tip(case):
    skeleton = case.skeleton
    k = sum(bone.weight_index >= 0 for bone in skeleton)
    validate_skeleton(skeleton, k)
    assert len(skeleton) == case.m
    assert any(bone.parent_index == -1 for bone in skeleton)
    assert sorted(b.weight_index for b in skeleton if b.weight_index >= 0) == list(range(k))
    for bone in skeleton:
        assert bone.length >= 0 and np.all(bone.xzx == 0)
        assert np.all(bone.xzx_min <= bone.xzx_max)
        if bone.parent_index != -1:
            np.testing.assert_array_equal(rest_tail(bone), rest_tip(skeleton[bone.parent_index]))


@QUICK
@given(skeleton_cases(1, 10))
def test_random_pose_lies_within_the_limits(case):
    A = case.pose()
    lower, upper = limits_of(case.skeleton)
    assert A.shape == (3 * case.m,)
    assert np.all((lower <= A) & (A <= upper))
    free = ~np.isfinite(lower) & ~np.isfinite(upper)
    assert np.all(np.abs(A[free]) <= 180)


@QUICK
@given(skeleton_cases(1, 10), seeds)
def test_permute_bones_keeps_every_bones_parent(case, seed):
    order = np.random.default_rng(seed).permutation(case.m)
    permuted = permute_bones(case.skeleton, order)
    for k, bone in enumerate(permuted):
        old = case.skeleton[order[k]]
        np.testing.assert_array_equal(bone.rest_T, old.rest_T)
        if old.parent_index == -1:
            assert bone.parent_index == -1
        else:
            assert order[bone.parent_index] == old.parent_index


def test_random_skeleton_shuffle_puts_some_parent_after_its_child():
    rng = np.random.default_rng(7)
    skeletons = [random_skeleton(rng, 10) for _ in range(10)]
    assert any(bone.parent_index > i for skeleton in skeletons
               for i, bone in enumerate(skeleton))
    in_order = random_skeleton(rng, 10, shuffle=False)
    assert all(bone.parent_index < i for i, bone in enumerate(in_order))


# ---------------------------------------------------------------------------
# euler_angles_to_transform
# ---------------------------------------------------------------------------

@QUICK
@given(angle_triples)
def test_euler_angles_to_transform_is_a_homogeneous_rotation(xzx):
    T = R.euler_angles_to_transform(xzx)
    assert T.shape == (4, 4)
    assert_rigid(T, atol=1e-13)
    np.testing.assert_array_equal(T[:3, 3], 0)


@QUICK
@given(angle_triples)
def test_euler_angles_to_transform_equals_rx3_rz2_rx1_by_rodrigues(xzx):
    np.testing.assert_allclose(R.euler_angles_to_transform(xzx)[:3, :3],
                               rotation_xzx(xzx), rtol=0, atol=1e-13)


@QUICK
@given(angle_triples)
def test_euler_angles_to_transform_accepts_lists(xzx):
    np.testing.assert_array_equal(R.euler_angles_to_transform(list(xzx)),
                                  R.euler_angles_to_transform(xzx))


def test_euler_angles_to_transform_takes_degrees_and_applies_theta1_first():
    E = lambda *xzx: R.euler_angles_to_transform(xzx)[:3, :3]  # noqa: E731
    np.testing.assert_allclose(E(0, 90, 0) @ X_AXIS, Y_AXIS, atol=1e-15)   # bend: x -> y
    np.testing.assert_allclose(E(90, 0, 0) @ Y_AXIS, Z_AXIS, atol=1e-15)   # twist: y -> z
    np.testing.assert_allclose(E(0, 0, 90) @ Y_AXIS, Z_AXIS, atol=1e-15)
    np.testing.assert_allclose(E(0, 180, 0) @ X_AXIS, -X_AXIS, atol=1e-15)
    np.testing.assert_allclose(E(0, 30, 0) @ X_AXIS, [math.cos(DEG * 30), math.sin(DEG * 30), 0],
                               atol=1e-15)
    # order: (90, 90, 0) twists first then bends, (0, 90, 90) bends then twists
    np.testing.assert_allclose(E(90, 90, 0) @ Y_AXIS, Z_AXIS, atol=1e-15)
    np.testing.assert_allclose(E(0, 90, 90) @ X_AXIS, Z_AXIS, atol=1e-15)
    np.testing.assert_allclose(E(0, 0, 0), np.eye(3), atol=0)


@QUICK
@given(st.floats(-720, 720), st.floats(-720, 720))
def test_euler_twists_add_up_when_the_bend_is_zero(t1, t3):
    np.testing.assert_allclose(R.euler_angles_to_transform([t1, 0, t3]),
                               R.euler_angles_to_transform([t1 + t3, 0, 0]), atol=1e-13)


# ---------------------------------------------------------------------------
# forward_kinematics
# ---------------------------------------------------------------------------

@QUICK
@given(skeleton_cases(1, 10))
def test_forward_kinematics_rest_pose_gives_identities(case):
    T = R.forward_kinematics(case.skeleton)
    assert T.shape == (case.m, 4, 4)
    np.testing.assert_allclose(T, np.broadcast_to(np.eye(4), T.shape), rtol=0, atol=1e-12)


@QUICK
@given(skeleton_cases(1, 10))
def test_forward_kinematics_gives_rigid_transforms(case):
    T = R.forward_kinematics(posed(case.skeleton, case.pose(within_limits=False)))
    for Ti in T:
        assert_rigid(Ti, atol=1e-12)


@QUICK
@given(skeleton_cases(1, 10, detached_probability=0.3))
def test_forward_kinematics_matches_the_recursive_definition(case):
    skeleton = posed(case.skeleton, case.pose(within_limits=False))
    expected = fk_by_definition(skeleton)
    scale = coordinate_scale(skeleton, expected)
    np.testing.assert_allclose(R.forward_kinematics(skeleton), expected,
                               rtol=0, atol=1e-13 * scale * depth(skeleton))


@QUICK
@given(skeleton_cases(1, 10, detached_probability=0.3))
def test_forward_kinematics_keeps_child_tails_on_parent_tips(case):
    skeleton = posed(case.skeleton, case.pose(within_limits=False))
    T = R.forward_kinematics(skeleton)
    atol = 1e-12 * coordinate_scale(skeleton, T) * depth(skeleton)
    for i, bone in enumerate(skeleton):
        p = bone.parent_index
        if p == -1:
            continue
        # A bone turns about its own tail, so its tail goes where its parent takes it ...
        np.testing.assert_allclose(apply(T[i], rest_tail(bone)),
                                   apply(T[p], rest_tail(bone)), rtol=0, atol=atol)
        # ... which is the parent's pose tip whenever the tail sits on the parent's tip.
        if np.array_equal(rest_tail(bone), rest_tip(skeleton[p])):
            parent_pose_tip = apply(T[p], rest_tip(skeleton[p]))
            np.testing.assert_allclose(apply(T[i], rest_tail(bone)), parent_pose_tip,
                                       rtol=0, atol=atol)


@QUICK
@given(skeleton_cases(1, 10), seeds)
def test_forward_kinematics_is_independent_of_bone_order(case, seed):
    skeleton = posed(case.skeleton, case.pose(within_limits=False))
    order = np.random.default_rng(seed).permutation(case.m)
    T = R.forward_kinematics(skeleton)
    T_permuted = R.forward_kinematics(permute_bones(skeleton, order))
    np.testing.assert_allclose(T_permuted, T[order], rtol=0, atol=1e-12)


@QUICK
@given(skeleton_cases(1, 10, root_probability=0.4))
def test_forward_kinematics_applies_a_roots_own_angles(case):
    skeleton = posed(case.skeleton, case.pose(within_limits=False))
    T = R.forward_kinematics(skeleton)
    for i, bone in enumerate(skeleton):
        if bone.parent_index != -1:
            continue
        expected = bone.rest_T @ homogeneous(rotation_xzx(bone.xzx)) @ np.linalg.inv(bone.rest_T)
        np.testing.assert_allclose(T[i], expected, rtol=0, atol=1e-12 * coordinate_scale(skeleton))
        np.testing.assert_allclose(apply(T[i], rest_tail(bone)), rest_tail(bone),
                                   rtol=0, atol=1e-12 * coordinate_scale(skeleton))


def test_forward_kinematics_bends_a_single_root_bone():
    bone = Bone(parent_index=-1, rest_T=homogeneous(np.eye(3), [1, 2, 3]), length=2.0,
                xzx=[0, 90, 0])
    T = R.forward_kinematics([bone])
    np.testing.assert_allclose(apply(T[0], [3, 2, 3]), [1, 4, 3], atol=1e-14)
    np.testing.assert_allclose(R.transformed_tips([bone], [0]), [1, 4, 3], atol=1e-14)


@QUICK
@given(skeleton_cases(1, 10))
def test_forward_kinematics_moving_a_bone_moves_only_its_subtree(case):
    skeleton = posed(case.skeleton, case.pose(within_limits=False))
    j = int(case.rng.integers(case.m))
    A = angles_of(skeleton)
    A[3 * j:3 * j + 3] += case.rng.uniform(10, 350, size=3)  # never a multiple of 360
    T, T_moved = R.forward_kinematics(skeleton), R.forward_kinematics(posed(skeleton, A))
    subtree = descendants(skeleton, j)
    for i in range(case.m):
        if i not in subtree:
            np.testing.assert_allclose(T_moved[i], T[i], rtol=0, atol=1e-12)
    assert np.max(np.abs(T_moved[j] - T[j])) > 1e-6  # the bone itself does move


@QUICK
@given(skeleton_cases(1, 8))
def test_forward_kinematics_leaves_the_skeleton_unchanged(case):
    skeleton = posed(case.skeleton, case.pose())
    before = deep_copy(skeleton)
    R.forward_kinematics(skeleton)
    assert_same_skeleton(skeleton, before)


# ---------------------------------------------------------------------------
# transformed_tips
# ---------------------------------------------------------------------------

@QUICK
@given(skeleton_cases(1, 8), st.integers(0, 6))
def test_transformed_tips_has_shape_3k(case, k):
    tips = R.transformed_tips(posed(case.skeleton, case.pose()), case.bones(k))
    assert isinstance(tips, np.ndarray) and tips.shape == (3 * k,)


@QUICK
@given(skeleton_cases(1, 8), st.integers(1, 6))
def test_transformed_tips_equals_T_b_rest_T_b_length_x(case, k):
    skeleton = posed(case.skeleton, case.pose(within_limits=False))
    b = case.bones(k)
    T = fk_by_definition(skeleton)
    expected = np.concatenate([(T[i] @ skeleton[i].rest_T @ [skeleton[i].length, 0, 0, 1])[:3]
                               for i in b])
    np.testing.assert_allclose(R.transformed_tips(skeleton, b), expected, rtol=0,
                               atol=1e-12 * coordinate_scale(skeleton) * depth(skeleton))


@QUICK
@given(skeleton_cases(1, 8), st.integers(1, 6))
def test_transformed_tips_stacks_one_tip_per_entry_of_b_in_order(case, k):
    skeleton = posed(case.skeleton, case.pose())
    b = case.bones(k)
    tips = R.transformed_tips(skeleton, b)
    for j, bone in enumerate(b):
        np.testing.assert_array_equal(tips[3 * j:3 * j + 3], R.transformed_tips(skeleton, [bone]))
    np.testing.assert_array_equal(R.transformed_tips(skeleton, b[::-1]),
                                  tips.reshape(-1, 3)[::-1].reshape(-1))


@QUICK
@given(skeleton_cases(1, 8))
def test_transformed_tips_repeated_indices_repeat_the_tip(case):
    skeleton = posed(case.skeleton, case.pose())
    i = int(case.rng.integers(case.m))
    tips = R.transformed_tips(skeleton, [i, i, i])
    np.testing.assert_array_equal(tips[0:3], tips[3:6])
    np.testing.assert_array_equal(tips[0:3], tips[6:9])


@QUICK
@given(skeleton_cases(1, 8, zero_length_probability=0.5))
def test_transformed_tips_of_a_zero_length_bone_is_its_pose_tail(case):
    skeleton = posed(case.skeleton, case.pose())
    T = R.forward_kinematics(skeleton)
    for i, bone in enumerate(skeleton):
        if bone.length == 0:
            np.testing.assert_allclose(R.transformed_tips(skeleton, [i]),
                                       apply(T[i], rest_tail(bone)), rtol=0, atol=1e-12)


# ---------------------------------------------------------------------------
# catmull_rom_interpolation
# ---------------------------------------------------------------------------

def key_scale(keys):
    """Magnitude of the values and of h·m on the curve (for rounding bounds)."""
    values = np.array([p for _, p in keys])
    times = np.array([t for t, _ in keys])
    scale = np.max(np.abs(values)) + 1
    if len(keys) > 1:
        slopes = np.abs(np.diff(values, axis=0)) / np.diff(times)[:, None]
        scale += np.max(slopes) * (np.max(np.abs(times)) + np.max(np.diff(times)) + 1)
    return scale


def documented_tangent(keys, i):
    times = [t for t, _ in keys]
    values = [np.asarray(p, dtype=float) for _, p in keys]
    before, after = max(i - 1, 0), min(i + 1, len(keys) - 1)
    return (values[after] - values[before]) / (times[after] - times[before])


@QUICK
@given(keyframe_lists(1, 6))
def test_catmull_rom_passes_through_the_keys(keys):
    atol = 1e-12 * key_scale(keys)
    for t, p in keys:
        value = R.catmull_rom_interpolation(keys, t)
        assert value.shape == (3,)
        np.testing.assert_allclose(value, p, rtol=0, atol=atol)


@QUICK
@given(keyframe_lists(3, 6))
def test_catmull_rom_is_c1_at_interior_keys_with_the_documented_tangent(keys):
    # On each segment the curve is a cubic in t, so the one-sided 4-point
    # stencils below are exact for it: no truncation error. Their rounding:
    # coefficients sum to 40/6 in magnitude, each value is off by at most
    # ~16 eps S (S = key_scale: 4 Hermite terms of size <= |p| or h|m|, and
    # t rounded to eps|t| moves the curve by <= |m| eps |t|), so the error is
    # <= 40/6 · 16 eps S / δ; we allow 10x that.
    f = lambda t: R.catmull_rom_interpolation(keys, t)  # noqa: E731
    times = [t for t, _ in keys]
    S = key_scale(keys)
    for i in range(1, len(keys) - 1):
        t = times[i]
        delta = min(times[i] - times[i - 1], times[i + 1] - times[i]) / 4
        right = (-11 * f(t) + 18 * f(t + delta) - 9 * f(t + 2 * delta) + 2 * f(t + 3 * delta)) / (6 * delta)
        left = (11 * f(t) - 18 * f(t - delta) + 9 * f(t - 2 * delta) - 2 * f(t - 3 * delta)) / (6 * delta)
        atol = 10 * 40 / 6 * 16 * EPS * S / delta
        np.testing.assert_allclose(right, left, rtol=0, atol=2 * atol)
        np.testing.assert_allclose(right, documented_tangent(keys, i), rtol=0, atol=atol)


@QUICK
@given(keyframe_lists(2, 6), st.floats(0, 1))
def test_catmull_rom_matches_the_documented_hermite_formula(keys, fraction):
    i = min(int(fraction * (len(keys) - 1)), len(keys) - 2)
    (t0, p0), (t1, p1) = keys[i], keys[i + 1]
    h = t1 - t0
    t = t0 + (fraction * (len(keys) - 1) - i) * h
    assume(t0 <= t < t1)
    s = (t - t0) / h
    m0, m1 = documented_tangent(keys, i), documented_tangent(keys, i + 1)
    expected = ((2 * s**3 - 3 * s**2 + 1) * p0 + (s**3 - 2 * s**2 + s) * h * m0
                + (-2 * s**3 + 3 * s**2) * p1 + (s**3 - s**2) * h * m1)
    np.testing.assert_allclose(R.catmull_rom_interpolation(keys, t), expected, rtol=0,
                               atol=1e-12 * key_scale(keys))


@QUICK
@given(keyframe_lists(2, 6), angle_triples, angle_triples, st.floats(-1, 1))
def test_catmull_rom_reproduces_a_linear_motion_exactly(keys, a, b, u):
    # non-uniform times from keyframe_lists, values on the line a + b t
    linear = [(t, a / 4 + b / 40 * t) for t, _ in keys]
    times = [t for t, _ in linear]
    t = times[0] + (u + 1) / 2 * (times[-1] - times[0])
    np.testing.assert_allclose(R.catmull_rom_interpolation(linear, t), a / 4 + b / 40 * t,
                               rtol=0, atol=1e-12 * key_scale(linear))


@QUICK
@given(keyframe_lists(1, 6), st.floats(1e-9, 100))
def test_catmull_rom_clamps_outside_the_key_times(keys, beyond):
    first, last = keys[0], keys[-1]
    np.testing.assert_array_equal(R.catmull_rom_interpolation(keys, first[0] - beyond), first[1])
    np.testing.assert_array_equal(R.catmull_rom_interpolation(keys, last[0] + beyond), last[1])
    np.testing.assert_array_equal(R.catmull_rom_interpolation(keys, last[0]), last[1])


@QUICK
@given(keyframe_lists(1, 1), st.floats(-100, 100))
def test_catmull_rom_one_key_returns_it(keys, t):
    np.testing.assert_array_equal(R.catmull_rom_interpolation(keys, t), keys[0][1])


def test_catmull_rom_no_keys_raise_value_error():
    with pytest.raises(ValueError):
        R.catmull_rom_interpolation([], 0.0)


@QUICK
@given(keyframe_lists(2, 6), st.data())
def test_catmull_rom_non_increasing_times_raise_value_error(keys, data):
    i = data.draw(st.integers(1, len(keys) - 1), label="broken key")
    equal = data.draw(st.booleans(), label="equal instead of decreasing")
    new_time = keys[i - 1][0] if equal else keys[i - 1][0] - data.draw(st.floats(0.01, 5))
    broken = list(keys)
    broken[i] = (new_time, keys[i][1])
    with pytest.raises(ValueError):
        R.catmull_rom_interpolation(broken, keys[0][0] + 0.001)


@QUICK
@given(keyframe_lists(2, 2), st.floats(0, 1))
def test_catmull_rom_two_keys_interpolate_linearly(keys, s):
    (t0, p0), (t1, p1) = keys
    t = t0 + s * (t1 - t0)
    np.testing.assert_allclose(R.catmull_rom_interpolation(keys, t),
                               p0 + (t - t0) / (t1 - t0) * (p1 - p0),
                               rtol=0, atol=1e-12 * key_scale(keys))


@QUICK
@given(keyframe_lists(1, 6), st.floats(-20, 30))
def test_catmull_rom_leaves_the_keyframes_unchanged(keys, t):
    before = [(k, p.copy()) for k, p in keys]
    R.catmull_rom_interpolation(keys, t)
    for (k, p), (k0, p0) in zip(keys, before):
        assert k == k0
        np.testing.assert_array_equal(p, p0)


# ---------------------------------------------------------------------------
# linear_blend_skinning
# ---------------------------------------------------------------------------

def skinning_inputs(case, n=None):
    """V (n, 3), posed T (m, 4, 4), W (n, k + extra) with k weighted bones."""
    rng = case.rng
    n = int(rng.integers(1, 20)) if n is None else n
    V = rng.uniform(-3, 3, size=(n, 3))
    T = R.forward_kinematics(posed(case.skeleton, case.pose(within_limits=False)))
    k = sum(bone.weight_index >= 0 for bone in case.skeleton)
    W = rng.uniform(0, 1, size=(n, k + int(rng.integers(0, 3))))
    return V, T, W


def weighted_bones(skeleton):
    return [j for j, bone in enumerate(skeleton) if bone.weight_index >= 0]


@QUICK
@given(skeleton_cases(1, 8), st.integers(0, 10))
def test_linear_blend_skinning_returns_n_by_3(case, n):
    V, T, W = skinning_inputs(case, n)
    U = R.linear_blend_skinning(V, case.skeleton, T, W)
    assert isinstance(U, np.ndarray) and U.shape == (n, 3)


@QUICK
@given(skeleton_cases(1, 8))
def test_linear_blend_skinning_matches_the_documented_sum(case):
    V, T, W = skinning_inputs(case)
    expected = np.zeros_like(V)
    for i in range(len(V)):
        for j, bone in enumerate(case.skeleton):
            if bone.weight_index >= 0:
                expected[i] += W[i, bone.weight_index] * (T[j] @ np.append(V[i], 1))[:3]
    np.testing.assert_allclose(R.linear_blend_skinning(V, case.skeleton, T, W), expected,
                               rtol=0, atol=1e-12 * max(1, np.max(np.abs(expected))))


@QUICK
@given(skeleton_cases(1, 8, weighted_probability=0.9))
def test_linear_blend_skinning_one_hot_weights_give_that_bones_rigid_motion(case):
    V, T, W = skinning_inputs(case)
    for j in weighted_bones(case.skeleton):
        one_hot = np.zeros_like(W)
        one_hot[:, case.skeleton[j].weight_index] = 1
        np.testing.assert_allclose(R.linear_blend_skinning(V, case.skeleton, T, one_hot),
                                   V @ T[j, :3, :3].T + T[j, :3, 3], rtol=0, atol=1e-12 * 10)


@QUICK
@given(skeleton_cases(1, 8, weighted_probability=0.9))
def test_linear_blend_skinning_identities_with_weights_summing_to_one_give_V(case):
    V, _, W = skinning_inputs(case)
    columns = [case.skeleton[j].weight_index for j in weighted_bones(case.skeleton)]
    assume(columns)
    W[:, columns] /= W[:, columns].sum(axis=1, keepdims=True)
    identities = np.broadcast_to(np.eye(4), (case.m, 4, 4)).copy()
    np.testing.assert_allclose(R.linear_blend_skinning(V, case.skeleton, identities, W), V,
                               rtol=0, atol=1e-14 * 10 * len(columns))


@QUICK
@given(skeleton_cases(1, 8, weighted_probability=0.5))
def test_linear_blend_skinning_bones_with_weight_index_minus_one_take_no_part(case):
    V, T, W = skinning_inputs(case)
    U = R.linear_blend_skinning(V, case.skeleton, T, W)
    T_other = T.copy()
    for j, bone in enumerate(case.skeleton):
        if bone.weight_index == -1:
            T_other[j] = random_rigid(case.rng, spread=100) * 7  # anything at all
    np.testing.assert_array_equal(R.linear_blend_skinning(V, case.skeleton, T_other, W), U)


@QUICK
@given(skeleton_cases(1, 8), st.floats(-3, 3), st.floats(-3, 3))
def test_linear_blend_skinning_is_linear_in_W(case, alpha, beta):
    V, T, W1 = skinning_inputs(case)
    W2 = case.rng.uniform(-1, 1, size=W1.shape)
    skin = lambda W: R.linear_blend_skinning(V, case.skeleton, T, W)  # noqa: E731
    np.testing.assert_allclose(skin(alpha * W1 + beta * W2), alpha * skin(W1) + beta * skin(W2),
                               rtol=0, atol=1e-12 * 100)


@QUICK
@given(skeleton_cases(1, 8, weighted_probability=0.9))
def test_linear_blend_skinning_does_not_renormalise_the_weights(case):
    V, T, W = skinning_inputs(case)
    columns = [case.skeleton[j].weight_index for j in weighted_bones(case.skeleton)]
    assume(columns)
    W[:, columns] *= 0.5 / W[:, columns].sum(axis=1, keepdims=True)   # rows sum to 0.5
    identities = np.broadcast_to(np.eye(4), (case.m, 4, 4)).copy()
    np.testing.assert_allclose(R.linear_blend_skinning(V, case.skeleton, identities, W), 0.5 * V,
                               rtol=0, atol=1e-13)
    np.testing.assert_allclose(R.linear_blend_skinning(V, case.skeleton, T, W),
                               0.5 * R.linear_blend_skinning(V, case.skeleton, T, 2 * W),
                               rtol=0, atol=1e-12 * 10)


@QUICK
@given(skeleton_cases(1, 8))
def test_linear_blend_skinning_leaves_its_inputs_unchanged(case):
    V, T, W = skinning_inputs(case)
    copies = V.copy(), T.copy(), W.copy(), deep_copy(case.skeleton)
    R.linear_blend_skinning(V, case.skeleton, T, W)
    for array, copy in zip((V, T, W), copies):
        np.testing.assert_array_equal(array, copy)
    assert_same_skeleton(case.skeleton, copies[3])


# ---------------------------------------------------------------------------
# copy_skeleton_at
# ---------------------------------------------------------------------------

ARRAY_FIELDS = ("rest_T", "xzx", "xzx_min", "xzx_max")


@QUICK
@given(skeleton_cases(1, 8), st.booleans())
def test_copy_skeleton_at_poses_new_bones_and_leaves_its_inputs_untouched(case, as_list):
    skeleton = posed(case.skeleton, case.pose())
    A = case.pose(within_limits=False)
    before, A_before = deep_copy(skeleton), A.copy()
    copy = R.copy_skeleton_at(skeleton, A.tolist() if as_list else A)
    assert_same_skeleton(skeleton, before)
    np.testing.assert_array_equal(A, A_before)
    assert len(copy) == case.m
    for i, (new, old) in enumerate(zip(copy, skeleton)):
        assert new is not old
        np.testing.assert_array_equal(new.xzx, A[3 * i:3 * i + 3])
        assert new.parent_index == old.parent_index and new.weight_index == old.weight_index
        assert new.length == old.length
        for name in ("rest_T", "xzx_min", "xzx_max"):
            np.testing.assert_array_equal(getattr(new, name), getattr(old, name))


@QUICK
@given(skeleton_cases(1, 8))
def test_copy_skeleton_at_shares_no_array_with_its_inputs(case):
    A = case.pose()
    copy = R.copy_skeleton_at(case.skeleton, A)
    inputs = [A] + [getattr(bone, name) for bone in case.skeleton for name in ARRAY_FIELDS]
    outputs = [getattr(bone, name) for bone in copy for name in ARRAY_FIELDS]
    for out in outputs:
        for array in inputs:
            assert not np.shares_memory(out, array)
    # and the new bones share none among themselves either
    for a in range(len(outputs)):
        for b in range(a + 1, len(outputs)):
            assert not np.shares_memory(outputs[a], outputs[b])


@QUICK
@given(skeleton_cases(1, 8), st.sampled_from([-3, -2, -1, 1, 2, 3, 4]))
def test_copy_skeleton_at_wrong_length_raises_value_error(case, wrong):
    size = max(0, 3 * case.m + wrong)
    assume(size != 3 * case.m)
    with pytest.raises(ValueError):
        R.copy_skeleton_at(case.skeleton, np.zeros(size))


# ---------------------------------------------------------------------------
# kinematics_jacobian
# ---------------------------------------------------------------------------

CENTRAL_STEP = 1e-4  # degrees


@SLOW
@given(skeleton_cases(1, 6), st.integers(1, 3))
def test_kinematics_jacobian_has_shape_3k_by_3m(case, k):
    J = R.kinematics_jacobian(posed(case.skeleton, case.pose()), case.bones(k))
    assert J.shape == (3 * k, 3 * case.m)


@SLOW
@given(skeleton_cases(1, 6), st.integers(1, 3))
def test_kinematics_jacobian_agrees_with_central_differences(case, k):
    skeleton = posed(case.skeleton, case.pose())
    b = case.bones(k)
    a = angles_of(skeleton)
    J = R.kinematics_jacobian(skeleton, b)
    central = central_difference(lambda A: R.transformed_tips(posed(skeleton, A), b), a,
                                 CENTRAL_STEP)
    delta = tip_rounding(skeleton, coordinate_scale(skeleton))
    r = reach(skeleton, b)
    tolerance = jacobian_error_bound(r, delta, CENTRAL_STEP)
    np.testing.assert_allclose(J, central, rtol=0, atol=tolerance)
    # The check has teeth: entries are up to (π/180)·reach, and the tolerance
    # is a small fraction of that (a Jacobian per radian is off by 57x).
    # (A tiny reach, e.g. a lone zero-length bone, has only tiny entries.)
    assert tolerance < 1e-3 * DEG * max(r, 1.0)


@SLOW
@given(skeleton_cases(1, 6), st.integers(1, 3))
def test_kinematics_jacobian_columns_of_non_ancestors_are_zero(case, k):
    skeleton = posed(case.skeleton, case.pose())
    b = case.bones(k)
    J = R.kinematics_jacobian(skeleton, b)
    for row, effector in enumerate(b):
        above = ancestors(skeleton, effector)
        for j in range(case.m):
            if j not in above:
                np.testing.assert_array_equal(J[3 * row:3 * row + 3, 3 * j:3 * j + 3], 0)


@SLOW
@given(skeleton_cases(1, 6))
def test_kinematics_jacobian_leaves_the_skeleton_unchanged(case):
    skeleton = posed(case.skeleton, case.pose())
    before = deep_copy(skeleton)
    R.kinematics_jacobian(skeleton, case.bones(2))
    assert_same_skeleton(skeleton, before)


# ---------------------------------------------------------------------------
# end_effectors_objective_and_gradient
# ---------------------------------------------------------------------------

@SLOW
@given(skeleton_cases(1, 8))
def test_objective_f_is_the_sum_of_squared_tip_distances(case):
    b, q = effectors_and_targets(case)
    f, _, _ = R.end_effectors_objective_and_gradient(case.skeleton, b, q)
    for _ in range(3):
        A = case.pose(within_limits=False)
        skeleton = posed(case.skeleton, A)
        T = fk_by_definition(skeleton)
        expected = sum(np.sum((apply(T[i], rest_tip(skeleton[i])) - q[3 * j:3 * j + 3]) ** 2)
                       for j, i in enumerate(b))
        value = f(A)
        assert isinstance(value, float)
        assert value == pytest.approx(expected, rel=1e-12, abs=1e-12)


@SLOW
@given(skeleton_cases(1, 8))
def test_objective_ignores_the_bones_own_angles(case):
    b, q = effectors_and_targets(case)
    A = case.pose()
    at_rest = R.end_effectors_objective_and_gradient(case.skeleton, b, q)
    elsewhere = R.end_effectors_objective_and_gradient(
        posed(case.skeleton, case.pose(within_limits=False)), b, q)
    assert at_rest[0](A) == elsewhere[0](A)
    np.testing.assert_array_equal(at_rest[1](A), elsewhere[1](A))


@SLOW
@given(skeleton_cases(1, 6))
def test_objective_grad_f_agrees_with_central_differences_of_f(case):
    b, q = effectors_and_targets(case)
    f, grad_f, _ = R.end_effectors_objective_and_gradient(case.skeleton, b, q)
    A = case.pose()
    skeleton = posed(case.skeleton, A)
    gradient = grad_f(A)
    assert gradient.shape == (3 * case.m,)
    central = central_difference(f, A, CENTRAL_STEP)
    # Tolerance. With residuals r_j = x_j - q_j and derivatives of x bounded
    # as above (|x^(i)| <= c^i rr, c = π/180, rr = reach):
    #   * reference: 2 J^T r with J off by <= eps_J per entry
    #     (jacobian_error_bound without the central part) and r off by delta
    #     per coordinate: error <= 2 sqrt(3k) (eps_J |r| + delta c rr);
    #   * central difference of f: truncation <= h²/6 max|f'''| with
    #     f''' = 2 Σ (3 x'·x'' + r·x''') <= 2 Σ (3 c³ rr² + |r_j| c³ rr);
    #     rounding <= δf / h with δf <= Σ (2 |r_j| sqrt(3) delta + 3 delta²) + 3k eps f.
    k = len(b)
    T = fk_by_definition(skeleton)
    residuals = np.array([apply(T[i], rest_tip(skeleton[i])) - q[3 * j:3 * j + 3]
                          for j, i in enumerate(b)])
    r_norms = np.linalg.norm(residuals, axis=1)
    rr = reach(skeleton, b)
    delta = tip_rounding(skeleton, max(coordinate_scale(skeleton), np.max(np.abs(q))))
    h = CENTRAL_STEP
    eps_J = JACOBIAN_STEP / 2 * DEG**2 * rr + 2 * delta / JACOBIAN_STEP
    reference = 2 * math.sqrt(3 * k) * (eps_J * np.linalg.norm(r_norms) + delta * DEG * rr)
    f3 = 2 * np.sum(3 * DEG**3 * rr**2 + r_norms * DEG**3 * rr)
    df = np.sum(2 * r_norms * math.sqrt(3) * delta + 3 * delta**2) + 3 * k * EPS * f(A)
    tolerance = reference + h**2 / 6 * f3 + df / h
    np.testing.assert_allclose(gradient, central.reshape(-1), rtol=0, atol=tolerance)


@QUICK
@given(skeleton_cases(1, 8), st.floats(0, 400))
def test_objective_proj_z_clamps_into_the_limits_and_is_idempotent(case, spread):
    b, q = effectors_and_targets(case)
    _, _, proj_z = R.end_effectors_objective_and_gradient(case.skeleton, b, q)
    lower, upper = limits_of(case.skeleton)
    A = case.rng.uniform(-spread, spread, size=3 * case.m)
    A_before = A.copy()
    P = proj_z(A)
    np.testing.assert_array_equal(A, A_before)                  # input untouched
    assert P is not A and not np.shares_memory(P, A)            # a new array
    assert np.all((lower <= P) & (P <= upper))                  # inside the limits
    np.testing.assert_array_equal(proj_z(P), P)                 # idempotent
    np.testing.assert_array_equal(P, np.minimum(np.maximum(A, lower), upper))  # entrywise clamp


@QUICK
@given(skeleton_cases(1, 8))
def test_objective_proj_z_is_the_identity_on_feasible_points(case):
    b, q = effectors_and_targets(case)
    _, _, proj_z = R.end_effectors_objective_and_gradient(case.skeleton, b, q)
    A = case.pose()  # within the limits, some angles exactly on them
    np.testing.assert_array_equal(proj_z(A), A)


@SLOW
@given(skeleton_cases(1, 6))
def test_objective_functions_leave_the_skeleton_unchanged(case):
    skeleton = posed(case.skeleton, case.pose())
    before = deep_copy(skeleton)
    b, q = effectors_and_targets(case)
    q_before = q.copy()
    f, grad_f, proj_z = R.end_effectors_objective_and_gradient(skeleton, b, q)
    A = case.pose()
    f(A), grad_f(A), proj_z(A)
    assert_same_skeleton(skeleton, before)
    np.testing.assert_array_equal(q, q_before)


# ---------------------------------------------------------------------------
# line_search
# ---------------------------------------------------------------------------

class Counting:
    """Wrap a function and count its calls."""

    def __init__(self, function):
        self.function, self.calls = function, 0

    def __call__(self, *args):
        self.calls += 1
        return self.function(*args)


def assert_line_search_result(f, proj_z, z, dz, max_step, sigma):
    """sigma is the first of max_step / 2^k, k = 0..64, that strictly lowers f, or 0."""
    assert isinstance(sigma, float)
    energy = f(z)
    candidates = [max_step / 2**k for k in range(MAX_HALVINGS + 1)]
    lowers = [f(proj_z(z + c * dz)) < energy for c in candidates]
    if sigma == 0:
        assert not any(lowers), "returned 0 though a step lowers f"
        return
    assert sigma in candidates, f"sigma = {sigma!r} is not max_step / 2^k, 0 <= k <= 64"
    k = candidates.index(sigma)
    assert lowers[k], "sigma does not strictly lower f"
    assert not any(lowers[:k]), "a longer step (e.g. 2*sigma) also strictly lowers f"


def ik_problem(case):
    b, q = effectors_and_targets(case)
    f, grad_f, proj_z = R.end_effectors_objective_and_gradient(case.skeleton, b, q)
    return f, grad_f, proj_z, case.pose()


@SLOW
@given(skeleton_cases(1, 6), st.sampled_from(["downhill", "uphill", "random"]),
       st.floats(-3, 4))
def test_line_search_returns_the_first_halving_that_strictly_lowers_ik_energy(case, kind,
                                                                          log_step):
    f, grad_f, proj_z, z = ik_problem(case)
    g = grad_f(z)
    dz = {"downhill": -g, "uphill": g,
          "random": case.rng.standard_normal(z.size) * 10}[kind]
    z_before, dz_before = z.copy(), dz.copy()
    counted = Counting(f)
    sigma = R.line_search(counted, proj_z, z, dz, 10.0**log_step)
    assert counted.calls <= MAX_HALVINGS + 2          # f(z) and at most 65 tries
    np.testing.assert_array_equal(z, z_before)
    np.testing.assert_array_equal(dz, dz_before)
    assert_line_search_result(f, proj_z, z, dz, 10.0**log_step, sigma)


@QUICK
@given(st.integers(1, 6).flatmap(lambda n: st.tuples(
    *[st.tuples(st.floats(-10, 10), st.floats(-10, 10), st.floats(0.1, 10))] * n)),
    st.floats(-3, 5))
def test_line_search_on_a_quadratic_stops_at_the_first_step_below_the_exact_bound(
        rows, log_step):
    z, c, d = (np.array(column) for column in zip(*rows))
    f = lambda x: float(np.sum(d * (x - c) ** 2))  # noqa: E731
    identity = lambda x: np.array(x, dtype=float)  # noqa: E731
    dz = -2 * d * (z - c)                          # steepest descent
    assume(np.max(np.abs(dz)) > 1e-6)
    max_step = 10.0**log_step
    sigma = R.line_search(f, identity, z, dz, max_step)
    assert_line_search_result(f, identity, z, dz, max_step, sigma)
    # g = -dz, so f(z + σ dz) - f(z) = σ g·dz + σ² dz·D dz = σ (σ dz·D dz - |dz|²)
    # is < 0 exactly when 0 < σ < σ* = |dz|² / (dz·D dz).
    bound = np.sum(dz**2) / np.sum(d * dz**2)
    k = next((k for k in range(MAX_HALVINGS + 1) if max_step / 2**k < bound), None)
    assume(k is not None)
    assume(abs(max_step / 2**k - bound) > 1e-9 * bound)   # clear of rounding at the bound
    assume(abs(max_step / 2**k) * np.max(np.abs(dz)) > 1e-6 * (1 + np.max(np.abs(z))))
    assert sigma == max_step / 2**k


@QUICK
@given(st.lists(st.floats(-10, 10), min_size=1, max_size=6), st.floats(-3, 5))
def test_line_search_uphill_or_zero_direction_returns_zero(z, log_step):
    z = np.array(z)
    c = np.zeros_like(z)
    assume(np.any(z != c))
    f = lambda x: float(np.sum((x - c) ** 2))  # noqa: E731
    identity = lambda x: np.array(x, dtype=float)  # noqa: E731
    # f(z + σ g) = (1 + 2σ)² f(z) >= f(z) for every σ >= 0: no step lowers f
    assert R.line_search(f, identity, z, 2 * (z - c), 10.0**log_step) == 0.0
    assert R.line_search(f, identity, z, np.zeros_like(z), 10.0**log_step) == 0.0


@QUICK
@given(st.lists(st.tuples(st.floats(-1, 1), st.floats(-5, 5)), min_size=1, max_size=6),
       st.floats(-3, 5))
def test_line_search_with_a_box_projection_returns_the_first_strictly_lowering_step(
        rows, log_step):
    z, c = (np.array(column) for column in zip(*rows))
    f = lambda x: float(np.sum((x - c) ** 2))  # noqa: E731
    box = lambda x: np.clip(x, -1, 1)  # noqa: E731
    dz = -2 * (z - c)
    z_before, dz_before = z.copy(), dz.copy()
    sigma = R.line_search(f, box, z, dz, 10.0**log_step)
    np.testing.assert_array_equal(z, z_before)
    np.testing.assert_array_equal(dz, dz_before)
    assert_line_search_result(f, box, z, dz, 10.0**log_step, sigma)


def test_line_search_tries_max_step_over_2_to_the_64_last_and_no_smaller():
    # f(σ) = (σ - c)² lowers f(0) = c² exactly for 0 < σ < 2c; all values are
    # powers of two or 3/4 of one, so everything below is exact.
    f = lambda x: float((x[0] - c) ** 2)  # noqa: E731
    identity = lambda x: np.array(x, dtype=float)  # noqa: E731
    c = 0.75 * 2.0**-64          # only the 65th try, σ = 2^-64, lowers f
    assert R.line_search(f, identity, np.zeros(1), np.ones(1), 1.0) == 2.0**-64
    c = 0.75 * 2.0**-65          # only a 66th try would: there is none
    assert R.line_search(f, identity, np.zeros(1), np.ones(1), 1.0) == 0.0


def test_line_search_judges_the_projected_point():
    # Unprojected, z + 10000 dz is far beyond the target; projected onto the box
    # it is the nearest feasible point, which lowers f: the first try succeeds.
    f = lambda x: float(np.sum((x - 5.0) ** 2))  # noqa: E731
    box = lambda x: np.clip(x, -1, 1)  # noqa: E731
    assert R.line_search(f, box, np.zeros(2), np.ones(2), 10000.0) == 10000.0


# ---------------------------------------------------------------------------
# projected_gradient_descent
# ---------------------------------------------------------------------------

@SLOW
@given(skeleton_cases(1, 5), st.integers(1, 4))
def test_pgd_never_raises_ik_energy_and_never_leaves_the_limits(case, iterations):
    f, grad_f, proj_z, z = ik_problem(case)
    lower, upper = limits_of(case.skeleton)
    z_before = z.copy()
    energies = [f(z)]
    current = z
    for _ in range(iterations):
        current = R.projected_gradient_descent(f, grad_f, proj_z, 1, current)
        energies.append(f(current))
        assert np.all((lower <= current) & (current <= upper))
    assert all(after <= before for before, after in zip(energies, energies[1:]))
    np.testing.assert_array_equal(z, z_before)
    # iterations compose: n iterations at once equal n single iterations
    np.testing.assert_array_equal(
        R.projected_gradient_descent(f, grad_f, proj_z, iterations, z), current)


@SLOW
@given(skeleton_cases(1, 5))
def test_pgd_returns_a_new_array_and_leaves_z_untouched(case):
    f, grad_f, proj_z, z = ik_problem(case)
    z_before = z.copy()
    for iterations in (0, 1):
        out = R.projected_gradient_descent(f, grad_f, proj_z, iterations, z)
        assert isinstance(out, np.ndarray) and out.shape == z.shape
        assert out is not z and not np.shares_memory(out, z)
        np.testing.assert_array_equal(z, z_before)
    np.testing.assert_array_equal(R.projected_gradient_descent(f, grad_f, proj_z, 0, z), z)


def test_pgd_max_iters_zero_returns_z_unchanged():
    z = np.array([1.0, -2.0, 3.0])
    grad_f = Counting(lambda x: 2 * x)
    out = R.projected_gradient_descent(lambda x: float(x @ x), grad_f, np.array, 0, z)
    np.testing.assert_array_equal(out, z)
    assert grad_f.calls == 0


@QUICK
@given(st.lists(st.tuples(st.floats(-10, 10), st.floats(-10, 10)), min_size=1, max_size=5),
       st.integers(1, 6))
def test_pgd_on_a_quadratic_follows_the_closed_form(rows, iterations):
    # f = |z - c|², dz = -2(z - c): f(z + σ dz) < f(z) iff σ < 1, so the line
    # search from 10000 settles on 10000 / 2^14 = 0.6103515625 every time and
    # z - c shrinks by the factor 1 - 2σ = -0.220703125 per iteration.
    z, c = (np.array(column) for column in zip(*rows))
    assume(np.max(np.abs(z - c)) > 1e-3)
    f = lambda x: float(np.sum((x - c) ** 2))  # noqa: E731
    grad_f = Counting(lambda x: 2 * (x - c))
    out = R.projected_gradient_descent(f, grad_f, lambda x: np.array(x), iterations, z)
    expected = c + (1 - 2 * 10000 / 2**14) ** iterations * (z - c)
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12 * (1 + np.max(np.abs(z - c))))
    assert grad_f.calls == iterations       # no early stop while f still falls


@QUICK
@given(st.lists(st.tuples(st.floats(-1, 1), st.floats(-5, 5)), min_size=1, max_size=5),
       st.integers(1, 6))
def test_pgd_with_a_box_projection_never_raises_f_nor_leaves_the_box(rows, iterations):
    z, c = (np.array(column) for column in zip(*rows))
    f = lambda x: float(np.sum((x - c) ** 2))  # noqa: E731
    out = R.projected_gradient_descent(f, lambda x: 2 * (x - c),
                                       lambda x: np.clip(x, -1, 1), iterations, z)
    assert f(out) <= f(z)
    assert np.all(np.abs(out) <= 1)


def test_pgd_stops_on_a_zero_gradient_or_a_zero_step():
    z = np.array([0.5, -0.25])
    grad_f = Counting(lambda x: np.zeros_like(x))
    out = R.projected_gradient_descent(lambda x: float(x @ x), grad_f, np.array, 50, z)
    np.testing.assert_array_equal(out, z)
    assert grad_f.calls == 1
    # f flat: no step strictly lowers it, sigma = 0, nothing can change any more
    grad_f = Counting(lambda x: np.ones_like(x))
    out = R.projected_gradient_descent(lambda x: 1.0, grad_f, np.array, 50, z)
    np.testing.assert_array_equal(out, z)
    assert grad_f.calls == 1


SMALL_CHAIN = dict(limits=False, root_probability=0.0, chain_probability=1.0,
                   zero_length_probability=0.0, length_range=(0.7, 1.4))


@pytest.mark.parametrize("seed", range(8))
def test_pgd_converges_on_a_reachable_target_for_a_small_chain(seed):
    # Fixed seeds, not Hypothesis: how fast this step rule converges depends
    # on the case. The line search takes the LONGEST halving of 10000 that
    # lowers f at all (no sufficient-decrease condition), which may sit just
    # below 2/λ_max of the Hessian; the stiffest direction then flips sign
    # each iteration and shrinks only slowly (seen: E falling by 0.5% per
    # iteration at E ~ 1e-5, for a chain whose J is conditioned to 2.5).
    # So "converges within N iterations" is a property of particular cases.
    case = SkeletonCase(seed, 2 + seed % 2, SMALL_CHAIN)
    skeleton = case.skeleton
    tip_bone = max(range(case.m), key=lambda i: len(ancestors(skeleton, i)))
    # A target pose where the chain is well conditioned (J's singular values
    # within a factor 4), away from the straight-arm singularity.
    for _ in range(100):
        target_pose = case.pose()
        sv = np.linalg.svd(R.kinematics_jacobian(posed(skeleton, target_pose), [tip_bone]),
                           compute_uv=False)
        if sv[0] < 4 * sv[2]:
            break
    target = R.transformed_tips(posed(skeleton, target_pose), [tip_bone])
    f, grad_f, proj_z = R.end_effectors_objective_and_gradient(skeleton, [tip_bone], target)
    start = target_pose + case.rng.uniform(-10, 10, size=3 * case.m)
    out = R.projected_gradient_descent(f, grad_f, proj_z, 400, start)
    assert f(out) < 1e-10, f"E = {f(out):.3g} after 400 iterations (from {f(start):.3g})"
