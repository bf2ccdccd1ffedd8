"""kinlib.views.browser_drag on the kernel's side: the skin weights it sends, and a
RigView that draws through it sends bone transforms, not the mesh (the browser half
is tests/browser/test_lecture_drag.py)."""
from __future__ import annotations

import numpy as np
import pytest

import kinlib

pytest.importorskip("anywidget")


@pytest.fixture(scope="module")
def lamp_tab():
    from autograder import reference
    from autograder.lab.lecture import ik_tab
    from kinlib import workbook

    workbook.use(reference)
    return ik_tab(kinlib.bundled_rig("desk-lamp"), background=False)


def test_top_bone_weights_keep_every_weight_of_a_vertex_with_at_most_four():
    from kinlib.views.browser_drag import top_bone_weights

    rig = kinlib.bundled_rig("hand")
    bones, weights = top_bone_weights(rig.skeleton, rig.W)
    per_bone = np.zeros((len(rig.V), len(rig.skeleton)))
    for j, bone in enumerate(rig.skeleton):
        if bone.weight_index >= 0:
            per_bone[:, j] = rig.W[:, bone.weight_index]
    rebuilt = np.zeros_like(per_bone)
    rows = np.repeat(np.arange(len(rig.V)), bones.shape[1])
    keep = bones.reshape(-1) >= 0
    np.add.at(rebuilt, (rows[keep], bones.reshape(-1)[keep]), weights.reshape(-1)[keep])
    few = (per_bone != 0).sum(axis=1) <= 4
    assert few.any()
    assert np.allclose(rebuilt[few], per_bone[few], atol=1e-7)
    assert np.all(weights[bones < 0] == 0)


def test_a_view_drawing_in_the_browser_sends_the_pose_and_not_the_mesh(lamp_tab):
    view, browser = lamp_tab.view, lamp_tab.targets.browser
    assert view.pose_sink is browser and not view.draws_in_browser   # until the JS says ready
    browser.ready = True                                             # what the browser sends
    rest_skin = view._position.array.copy()
    angles = np.zeros(3 * len(view.rig.skeleton))
    angles[3:6] = (10.0, 20.0, 0.0)
    view.show_pose(angles)
    assert np.array_equal(view._position.array, rest_skin), "the mesh was sent"
    T = np.asarray(browser.pose["T"]).reshape(-1, 4, 4).transpose(0, 2, 1)
    assert np.allclose(T, view.transforms)
    assert np.allclose(np.reshape(browser.pose["tips"], (-1, 3)), view.effectors)


def test_a_target_moved_in_the_browser_is_solved_and_the_release_updates_the_sliders(lamp_tab):
    targets, browser = lamp_tab.targets, lamp_tab.targets.browser
    goal = targets.targets + np.array([0.0, -0.02, 0.01])
    browser.held = 0                                                 # pressed in the browser
    before = np.linalg.norm(lamp_tab.view.effectors - goal, axis=1).max()
    browser.targets = goal.tolist()                                  # moved there
    assert np.allclose(targets.targets, goal)
    assert np.linalg.norm(lamp_tab.view.effectors - goal, axis=1).max() < before
    browser.held = -1                                                # released
    assert [s.value for s in targets.sliders[0]] == pytest.approx(goal[0], abs=targets.sliders[0][0].step)
    assert np.allclose(targets.targets, goal), "the slider's rounding moved the released target"


def test_a_late_slider_echo_of_an_older_target_moves_nothing(lamp_tab):
    targets = lamp_tab.targets
    first = targets.targets
    second = first + np.array([0.03, 0.0, 0.0])
    targets.set_targets(first, notify=False)
    targets.set_targets(second, notify=False)
    slider = targets.sliders[0][0]
    echo = slider.min + round((first[0, 0] - slider.min) / slider.step) * slider.step
    slider.value = echo                          # the browser's rounded copy of the first, late
    assert np.allclose(targets.targets, second), "a late echo moved the target back"
    slider.value = second[0, 0] - 0.02           # a real move with the mouse still counts
    assert targets.targets[0, 0] == pytest.approx(second[0, 0] - 0.02)


def test_the_pose_tabs_slider_sends_the_pose_and_not_the_mesh():
    from autograder import reference
    from autograder.lab.lecture.lecture_app import _pose_tab
    from kinlib import workbook

    workbook.use(reference)
    tab = _pose_tab(kinlib.bundled_rig("hand"), bundled=True)
    view = tab.view
    assert view.pose_sink is not None and not view.pose_sink.targets   # nothing to drag here
    view.pose_sink.ready = True                                       # what the browser sends
    rest_skin = view._position.array.copy()
    movable = next(s for s in tab.sliders.sliders if not s.disabled)
    movable.value = movable.max                                       # as the student moves it
    assert np.array_equal(view._position.array, rest_skin), "the mesh was sent"
    T = np.asarray(view.pose_sink.pose["T"]).reshape(-1, 4, 4).transpose(0, 2, 1)
    assert np.allclose(T, view.transforms) and not np.allclose(T, np.eye(4))
