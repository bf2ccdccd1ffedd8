"""Properties of the reference forward_kinematics, on random skeletons.

Oracles, helpers and the derivation of tolerances: reference_oracles.py.
"""
import numpy as np
from hypothesis import given

from autograder import reference
from kinlib import Bone
from kinlib.random_skeleton import permute_bones
from reference_oracles import (rotation_xzx, homogeneous, posed, angles_of, fk_by_definition,
                               rest_tail, rest_tip, apply, descendants, depth, deep_copy,
                               assert_same_skeleton, assert_rigid, coordinate_scale)
from strategies import QUICK, seeds, skeleton_cases


# ---------------------------------------------------------------------------
# forward_kinematics
# ---------------------------------------------------------------------------

@QUICK
@given(skeleton_cases(1, 10))
def test_forward_kinematics_rest_pose_gives_identities(case):
    T = reference.forward_kinematics(case.skeleton)
    assert T.shape == (case.m, 4, 4)
    np.testing.assert_allclose(T, np.broadcast_to(np.eye(4), T.shape), rtol=0, atol=1e-12)


@QUICK
@given(skeleton_cases(1, 10))
def test_forward_kinematics_gives_rigid_transforms(case):
    T = reference.forward_kinematics(posed(case.skeleton, case.pose(within_limits=False)))
    for Ti in T:
        assert_rigid(Ti, atol=1e-12)


@QUICK
@given(skeleton_cases(1, 10, detached_probability=0.3))
def test_forward_kinematics_matches_the_recursive_definition(case):
    skeleton = posed(case.skeleton, case.pose(within_limits=False))
    expected = fk_by_definition(skeleton)
    scale = coordinate_scale(skeleton, expected)
    np.testing.assert_allclose(reference.forward_kinematics(skeleton), expected,
                               rtol=0, atol=1e-13 * scale * depth(skeleton))


@QUICK
@given(skeleton_cases(1, 10, detached_probability=0.3))
def test_forward_kinematics_keeps_child_tails_on_parent_tips(case):
    skeleton = posed(case.skeleton, case.pose(within_limits=False))
    T = reference.forward_kinematics(skeleton)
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
    T = reference.forward_kinematics(skeleton)
    T_permuted = reference.forward_kinematics(permute_bones(skeleton, order))
    np.testing.assert_allclose(T_permuted, T[order], rtol=0, atol=1e-12)


@QUICK
@given(skeleton_cases(1, 10, root_probability=0.4))
def test_forward_kinematics_applies_a_roots_own_angles(case):
    skeleton = posed(case.skeleton, case.pose(within_limits=False))
    T = reference.forward_kinematics(skeleton)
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
    T = reference.forward_kinematics([bone])
    np.testing.assert_allclose(apply(T[0], [3, 2, 3]), [1, 4, 3], atol=1e-14)
    np.testing.assert_allclose(reference.transformed_tips([bone], [0]), [1, 4, 3], atol=1e-14)


@QUICK
@given(skeleton_cases(1, 10))
def test_forward_kinematics_moving_a_bone_moves_only_its_subtree(case):
    skeleton = posed(case.skeleton, case.pose(within_limits=False))
    j = int(case.rng.integers(case.m))
    A = angles_of(skeleton)
    A[3 * j:3 * j + 3] += case.rng.uniform(10, 350, size=3)  # never a multiple of 360
    T, T_moved = reference.forward_kinematics(skeleton), reference.forward_kinematics(posed(skeleton, A))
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
    reference.forward_kinematics(skeleton)
    assert_same_skeleton(skeleton, before)
