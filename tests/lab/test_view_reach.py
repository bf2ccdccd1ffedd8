"""The framed sphere of a skinned rig (``geometry.reach_radius`` with the skin's weights).

A skinned vertex is the weighted mean of where its bones carry it, so its bound
is the weighted mean of its bones' bounds: the course's chimpanzee hand (weights
computed, a little on many bones) was framed to 3.2x its rest radius, now 1.6x,
and every sampled pose within the limits still stays inside.
"""
import numpy as np
import pytest

from autograder.lab.lecture.rig_menu import rig_menu
from kinlib.random_skeleton import random_pose
from kinlib.views import RigView
from kinlib.views.geometry import reach_radius
from posed_rigs import reached_points


@pytest.fixture(scope="module")
def chimpanzee_hand(course_data):
    entries, _ = rig_menu(course_data)
    entry = next(entry for entry in entries if entry.key == "course/chimpanzee-hand")
    return entry.rig, RigView(entry.rig, projector=True)


def test_the_chimpanzee_hand_is_framed_tighter_and_no_sampled_pose_leaves_it(chimpanzee_hand):
    rig, view = chimpanzee_hand
    assert view.reach <= 2.0 * view.scale, (view.reach, view.scale)
    rng = np.random.default_rng(0)
    farthest = max(np.linalg.norm(reached_points(rig, random_pose(rng, rig.skeleton))
                                  - view.centre, axis=1).max() for _ in range(40))
    assert farthest <= view.reach


def test_weights_that_do_not_sum_to_one_fall_back_to_the_largest_bound():
    import kinlib
    rig = kinlib.bundled_rig("hand")
    view = RigView(rig, projector=True)
    points = np.asarray(rig.V, dtype=float)
    W = np.zeros((len(points), len(rig.skeleton)))
    for b, bone in enumerate(rig.skeleton):
        W[:, b] = np.asarray(rig.W)[:, bone.weight_index]
    moves = W != 0
    largest = reach_radius(rig.skeleton, points, moves, view.centre)
    assert reach_radius(rig.skeleton, points, moves, view.centre, 2 * W) == pytest.approx(largest)
    assert reach_radius(rig.skeleton, points, moves, view.centre, W) <= largest
