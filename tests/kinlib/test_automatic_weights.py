"""Computed skinning weights: non-negative, a partition of unity, smooth, and a
posed course hand without spikes."""
import numpy as np
import pytest

import kinlib
from autograder import reference
from kinlib.automatic_weights import automatic_weights, cotangent_laplacian


@pytest.fixture(scope="module")
def hand(course_data):
    return kinlib.read_rig(course_data / "chimpanzee-hand.json", weights="compute")


def _edges(F):
    return np.vstack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])


def test_cotangent_laplacian_is_symmetric_and_kills_constants():
    rig = kinlib.bundled_rig("desk-lamp")
    L = cotangent_laplacian(rig.V, rig.F)
    assert abs(L - L.T).max() < 1e-12
    assert np.abs(L @ np.ones(len(rig.V))).max() < 1e-9


def test_course_hand_gets_weights_that_are_nonnegative_and_sum_to_one(hand):
    assert hand.W.shape == (len(hand.V), max(b.weight_index for b in hand.skeleton) + 1)
    assert hand.W.min() >= 0
    assert np.abs(hand.W.sum(axis=1) - 1).max() < 1e-12


def test_computed_weights_are_smooth_across_edges(hand):
    E = _edges(hand.F)
    jump = np.abs(hand.W[E[:, 0]] - hand.W[E[:, 1]]).max(axis=1)
    # a nearest-bone assignment jumps by 1 across the seams; diffusion spreads it out
    assert np.quantile(jump, 0.99) < 0.2 and jump.max() < 0.6


def test_course_hand_posed_with_computed_weights_has_no_spikes(hand):
    A = np.concatenate([reference.catmull_rom_interpolation(keys, 1.0) if keys else np.zeros(3)
                        for keys in hand.fk_anim])   # the fist of its animation
    posed = reference.copy_skeleton_at(hand.skeleton, A)
    U = reference.linear_blend_skinning(hand.V, hand.skeleton, reference.forward_kinematics(posed), hand.W)
    E = _edges(hand.F)
    stretch = (np.linalg.norm(U[E[:, 0]] - U[E[:, 1]], axis=1)
               / np.linalg.norm(hand.V[E[:, 0]] - hand.V[E[:, 1]], axis=1))
    assert stretch.max() < 2.0      # measured 1.48: no edge flies off
    assert np.isfinite(U).all()


def test_weights_follow_the_nearest_bone_mostly_on_a_painted_rig(course_data):
    arm = kinlib.read_rig(course_data / "robot-arm.json")
    W = automatic_weights(arm.V, arm.F, arm.skeleton)
    assert (W.argmax(axis=1) == arm.W.argmax(axis=1)).mean() > 0.75   # measured 0.83
