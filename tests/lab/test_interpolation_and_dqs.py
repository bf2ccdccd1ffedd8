"""Kochanek-Bartels, slerp and dual-quaternion skinning (lecturer-side extras)."""
import numpy as np
import pytest

import kinlib
from autograder import reference
from kinlib.dual_quaternion_skinning import dual_quaternion_skinning, mesh_volume
from autograder.lab.interpolation import kochanek_bartels, linear_interpolation, slerp_rotation
from kinlib.quaternions import matrix_from_quaternion, quaternion_from_matrix
from kinlib.random_skeleton import random_pose


def _random_keys(rng, n):
    return [(float(t), rng.uniform(-180, 180, 3)) for t in np.cumsum(rng.uniform(0.1, 2.0, n))]


@pytest.mark.parametrize("seed", range(5))
def test_tcb_with_zero_tension_continuity_bias_is_our_catmull_rom(seed):
    rng = np.random.default_rng(seed)
    keys = _random_keys(rng, int(rng.integers(2, 8)))
    for t in np.linspace(keys[0][0] - 1, keys[-1][0] + 1, 97):
        assert np.allclose(kochanek_bartels(keys, t), reference.catmull_rom_interpolation(keys, t),
                           rtol=0, atol=1e-9)


def test_tcb_passes_through_the_keys_and_full_tension_stops_at_each_key():
    keys = _random_keys(np.random.default_rng(7), 5)
    for t, p in keys:
        assert np.allclose(kochanek_bartels(keys, t, 0.3, -0.5, 0.8), p)
    t_mid, eps = keys[2][0], 1e-7
    at_key = kochanek_bartels(keys, t_mid, tension=1)
    for side in (-1, 1):   # one-sided slopes: zero tangents, the curve comes to rest at the key
        slope = (kochanek_bartels(keys, t_mid + side * eps, tension=1) - at_key) / (side * eps)
        assert np.max(np.abs(slope)) < 1e-3


def test_linear_interpolation_is_straight_between_keys():
    keys = [(0.0, np.zeros(3)), (2.0, np.array([10.0, -20.0, 4.0]))]
    assert np.allclose(linear_interpolation(keys, 0.5), [2.5, -5.0, 1.0])


def test_quaternions_round_trip_rotations():
    for angles in np.random.default_rng(3).uniform(-180, 180, size=(50, 3)):
        T = reference.euler_angles_to_transform(angles)
        q = quaternion_from_matrix(T)
        assert abs(np.linalg.norm(q) - 1) < 1e-12
        assert np.allclose(matrix_from_quaternion(q), T, atol=1e-12)


def test_slerp_keeps_unit_quaternions_hits_the_keys_and_turns_at_constant_speed():
    keys = [(0.0, np.array([10.0, 40.0, -20.0])), (1.5, np.array([-60.0, 100.0, 30.0]))]
    for t, p in keys:
        assert np.allclose(slerp_rotation(keys, t), reference.euler_angles_to_transform(p), atol=1e-12)
    samples = [slerp_rotation(keys, t) for t in np.linspace(0, 1.5, 16)]
    quaternions = [quaternion_from_matrix(T) for T in samples]
    assert all(abs(np.linalg.norm(q) - 1) < 1e-12 for q in quaternions)
    steps = [np.arccos(np.clip(np.trace(a[:3, :3].T @ b[:3, :3]) / 2 - 0.5, -1, 1))
             for a, b in zip(samples, samples[1:])]
    assert np.ptp(steps) < 1e-9


@pytest.mark.parametrize("name", ["hand", "tentacle", "robot-arm"])
def test_dqs_equals_lbs_for_rigid_one_bone_weights(name):
    rig = kinlib.bundled_rig(name)
    posed = reference.copy_skeleton_at(rig.skeleton, random_pose(np.random.default_rng(1), rig.skeleton))
    T = reference.forward_kinematics(posed)
    one_hot = np.zeros_like(rig.W)
    one_hot[np.arange(len(rig.V)), rig.W.argmax(axis=1)] = 1
    assert np.allclose(dual_quaternion_skinning(rig.V, rig.skeleton, T, one_hot),
                       reference.linear_blend_skinning(rig.V, rig.skeleton, T, one_hot), atol=1e-12)


def test_dqs_keeps_the_volume_of_a_tentacle_twisted_180_degrees_better_than_lbs():
    rig = kinlib.bundled_rig("tentacle")
    A = np.zeros(3 * len(rig.skeleton))
    A[3 * 12] = 180.0                        # one joint twisted half a turn
    T = reference.forward_kinematics(reference.copy_skeleton_at(rig.skeleton, A))
    rest = mesh_volume(rig.V, rig.F)
    lbs = mesh_volume(reference.linear_blend_skinning(rig.V, rig.skeleton, T, rig.W), rig.F) / rest
    dqs = mesh_volume(dual_quaternion_skinning(rig.V, rig.skeleton, T, rig.W), rig.F) / rest
    # measured: LBS loses 1.28 % of the volume, DQS 0.05 %
    assert abs(1 - lbs) > 0.01
    assert abs(1 - dqs) < abs(1 - lbs) / 10
