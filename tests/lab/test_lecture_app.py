"""The lecturer's page (autograder.lab.lecture.lecture_app), without a browser.

Widgets are driven from the kernel side as the browser would: setting a
Dropdown's or slider's value, a Picker's point.
"""
import nbformat
import numpy as np
import pytest
from nbclient import NotebookClient

import kinlib
from autograder import reference
from autograder.lab.lecture import lecture_app, rig_menu
from conftest import REPO

LECTURE_PAGE = REPO / "notebooks" / "demo" / "lecture.ipynb"


@pytest.fixture
def no_course_data(tmp_path, monkeypatch):
    """An empty course-data folder: only our own rigs (and no env variable in the way)."""
    monkeypatch.delenv("KINLIB_COURSE_DATA", raising=False)
    return tmp_path


def reachable_targets(rig, seed=0):
    """Effector positions of a random pose within the limits: targets IK can reach exactly."""
    from kinlib.random_skeleton import random_pose
    pose = random_pose(np.random.default_rng(seed), rig.skeleton)
    posed = reference.copy_skeleton_at(rig.skeleton, pose)
    return reference.transformed_tips(posed, np.asarray(rig.ik_constraints)).reshape(-1, 3)


def test_app_builds_four_tabs_for_every_bundled_rig(no_course_data):
    app = lecture_app(no_course_data)
    assert [entry.key for entry in app.entries] == list(kinlib.BUNDLED_RIGS)
    for name in kinlib.BUNDLED_RIGS:
        app.rig_select.value = name
        assert app.tabs.titles == ("Pose", "Keyframes", "IK", "Race")
        built = (app.pose, app.keyframes, app.ik, app.race)     # each built when asked for
        assert tuple(box.children[0] for box in app.tabs.children) == built     # in its tab's box
        assert app.pose.view.rig.name == app.ik.view.rig.name == kinlib.bundled_rig(name).name


def test_app_offers_and_builds_every_course_rig(course_data):
    app = lecture_app(course_data)
    course = [entry for entry in app.entries if entry.key.startswith("course/")]
    assert sorted(entry.path.name for entry in course) == sorted(p.name for p in course_data.glob("*.json"))
    for entry in course:
        assert entry.error == "", entry.error
        app.rig_select.value = entry.key
        assert len(app.tabs.children) == 4
        assert app.pose.view.rig is entry.rig


def test_lbs_dqs_switch_only_where_the_rig_has_weights(no_course_data):
    app = lecture_app(no_course_data)
    app.rig_select.value = "tentacle"
    assert app.pose.skinning in app.pose.controls.children
    rig = kinlib.bundled_rig("robot-arm")
    rig.W = None
    from autograder.lab.lecture.lecture_app import _pose_tab
    unweighted = _pose_tab(rig)
    assert unweighted.skinning not in unweighted.controls.children


def test_choosing_a_rig_rebuilds_the_tabs_and_closes_the_old_ones(no_course_data):
    app = lecture_app(no_course_data)
    app.rig_select.value = "hand"
    old_pose, old_renderer = app.pose, app.pose.view.renderer
    app.rig_select.value = "desk-lamp"
    assert app.pose is not old_pose and app.tabs.children[0].children == (app.pose,)
    assert app.pose.view.rig.name == kinlib.bundled_rig("desk-lamp").name
    assert old_pose.comm is None and old_renderer.comm is None      # closed


def test_moving_a_pose_slider_changes_the_vertex_buffer(no_course_data):
    app = lecture_app(no_course_data)
    app.rig_select.value = "hand"
    position = app.pose.view.mesh.geometry.attributes["position"]
    before = np.array(position.array)
    slider = next(s for s in app.pose.sliders.sliders if not s.disabled and s.max - s.min >= 30)
    slider.value = slider.min + 0.75 * (slider.max - slider.min)
    assert np.abs(np.array(position.array) - before).max() > 1e-4
    assert "kin-pose-slider" in slider._dom_classes


def test_a_picker_drag_moves_the_effector_towards_the_target(no_course_data):
    app = lecture_app(no_course_data)
    app.rig_select.value = "hand"
    ik = app.ik
    press_on_target(ik.targets, 0)
    assert not ik.view.orbit.enabled                   # the mouse drags the target, not the camera
    assert ik.targets.plane.visible
    target = ik.targets.targets
    target[0] = reachable_targets(ik.view.rig)[0]      # somewhere the first finger can reach
    start_gap = np.linalg.norm(ik.view.effectors[0] - target[0])
    energy_before = float(np.sum((ik.view.effectors - target) ** 2))
    ik.targets.picker.point = tuple(target[0] - ik.view.centre)   # the Picker reports world points
    assert np.allclose(ik.targets.targets, target)
    assert ik.settle(60)
    energy_after = float(np.sum((ik.view.effectors - target) ** 2))
    assert energy_after < energy_before
    gap = np.linalg.norm(ik.view.effectors - target, axis=1).max()
    assert gap < start_gap
    assert ik.status.value.startswith(f"distance {gap:.5f}")


def press_on_target(targets, j):
    """What the browser sends when the mouse is pressed on target j: the press Picker's hit."""
    picker = targets.press_picker
    with picker.hold_trait_notifications():
        picker.object = targets.handles[j]
        picker.point = tuple(targets.targets[j] - targets.view.centre + 1e-4)


def release(targets, world_point):
    picker = targets.release_picker
    with picker.hold_trait_notifications():
        picker.object = targets.plane
        picker.point = tuple(world_point)


def test_pressing_on_a_target_drags_it_and_releasing_ends_the_drag(no_course_data):
    from autograder.lab.lecture import ik_tab
    rig = kinlib.bundled_rig("desk-lamp")
    tab = ik_tab(rig, background=False)
    targets = tab.targets
    assert targets.drag_button not in targets.widget.children[0].children   # no toggle
    targets.picker.point = (0.1, 0.2, 0.3)            # a mouse move without a press: nothing
    assert np.allclose(targets.targets, tab.view.effectors)
    press_on_target(targets, 0)
    assert targets.dragging and not tab.view.orbit.enabled
    goal = reachable_targets(rig)[0]
    before = np.linalg.norm(tab.view.effectors[0] - goal)
    targets.picker.point = tuple(goal - tab.view.centre + 0.001)
    release(targets, goal - tab.view.centre)
    assert not targets.dragging and tab.view.orbit.enabled and not targets.plane.visible
    assert np.allclose(targets.targets[0], goal)      # the release point is the last target
    assert np.linalg.norm(tab.view.effectors[0] - goal) < 0.5 * before
    targets.picker.point = (0.0, 0.5, 0.0)            # moves after the release: nothing
    assert np.allclose(targets.targets[0], goal)
    handle = targets.handles[0].position
    assert np.allclose(handle, goal)                  # the handle followed the target


def test_only_the_newest_target_is_solved_while_the_solver_is_busy():
    from autograder.lab.lecture.latest_only import LatestOnly
    import threading
    gate, seen = threading.Event(), []

    def work(value):
        gate.wait(30)
        seen.append(value)

    worker = LatestOnly(work)
    for value in range(5):
        worker.submit(value)
    gate.set()
    assert worker.wait(30)
    assert seen[-1] == 4 and len(seen) <= 2            # 0 (already running) and/or 4, none between


def test_a_rig_without_ik_constraints_gets_its_leaf_bones_as_effectors(course_data):
    from autograder.lab.lecture import ik_tab
    rig = kinlib.read_rig(course_data / "robot-arm.json")
    assert np.asarray(rig.ik_constraints).size == 0
    tab = ik_tab(rig, background=False)
    kids = kinlib.children(rig.skeleton)
    assert list(tab.rig.ik_constraints) == [i for i in range(len(rig.skeleton)) if not kids[i]]
    assert "no IK effectors" in tab.note.value and np.asarray(rig.ik_constraints).size == 0


def test_course_rigs_open_on_a_movable_bone_with_names_and_weights(course_data, monkeypatch, tmp_path):
    monkeypatch.setenv("KINLIB_CACHE", str(tmp_path / "cache"))
    app = lecture_app(course_data)
    hand = next(entry for entry in app.entries if entry.key == "course/chimpanzee-hand")
    assert hand.rig.W is not None and "weights computed" in hand.label
    assert list((tmp_path / "cache").glob("weights-chimpanzee-hand-*.npy"))
    again = lecture_app(course_data)                  # read back from the cache: the same weights
    assert np.array_equal(next(e for e in again.entries if e.key == hand.key).rig.W, hand.rig.W)
    for entry in app.entries:
        app.rig_select.value = entry.key
        selector = app.pose.sliders.bone_selector
        bone = selector.value
        assert not all(s.disabled for s in app.pose.sliders.sliders[3 * bone:3 * bone + 3]), entry.key
    app.rig_select.value = "hand"
    labels = [label for label, _ in app.pose.sliders.bone_selector.options]
    assert labels[:3] == ["wrist", "thumb 1", "thumb 2"] and "index 3, effector" in labels
    app.rig_select.value = "course/ikea-lamp"
    assert [label for label, _ in app.pose.sliders.bone_selector.options][0] == "bone 0 (root)"


def test_the_tentacle_twist_preset_pinches_lbs_but_not_dqs(no_course_data):
    app = lecture_app(no_course_data)
    app.rig_select.value = "tentacle"
    pose = app.pose
    pose.preset.apply()
    bone = 11
    assert pose.sliders.angles[3 * bone] == 160.0
    lbs = np.array(pose.view.mesh.geometry.attributes["position"].array)
    pose.skinning.value = "dqs"
    dqs = np.array(pose.view.mesh.geometry.attributes["position"].array)

    posed = reference.copy_skeleton_at(pose.view.rig.skeleton, pose.sliders.angles)
    T = reference.forward_kinematics(posed)
    joint = T[bone] @ pose.view.rig.skeleton[bone].rest_T        # the twisted joint's frame

    def radius(U):                  # mean distance from the bone's axis, across the joint
        relative = U - joint[:3, 3]
        along = relative @ joint[:3, 0]
        near = np.abs(along) < 0.004
        return np.linalg.norm(relative[near] - np.outer(along[near], joint[:3, 0]), axis=1).mean()
    rest = radius(pose.view.rig.V)
    assert radius(lbs) < 0.3 * rest                  # the candy wrapper
    assert abs(radius(dqs) - rest) < 1e-6 * rest     # dual quaternions keep the tube round


def test_race_honours_the_iteration_slider_and_says_out_of_reach(no_course_data):
    app = lecture_app(no_course_data)
    app.rig_select.value = "hand"
    far = app.ik.targets.targets + 10 * app.ik.view.scale     # far beyond the fingers
    app.ik.targets.set_targets(far)
    app.race.iterations.value = 40
    runs = app.race.race()
    for run in runs[:3]:
        assert len(run.energies) - 1 <= 40, (run.solver, len(run.energies))
    assert "out of reach: best E = " in app.race.table.value
    assert app.race.plot.value.startswith("<svg")


def test_a_drag_move_gives_the_pose_of_the_plain_reference_solver(no_course_data):
    from autograder.lab.lecture import ik_tab
    from autograder.lab.solvers import IKProblem, levenberg_marquardt
    rig = kinlib.bundled_rig("hand")
    tab = ik_tab(rig, background=False)
    start = tab.angles.copy()
    target = reachable_targets(rig, seed=3)
    tab.targets.set_targets(target)
    plain = levenberg_marquardt(IKProblem(rig.skeleton, rig.ik_constraints, target),
                                tab.iterations.value, start)
    assert np.abs(tab.angles - plain.angles).max() < 1e-8


def test_race_gives_four_runs_and_ipopt_is_the_lowest(no_course_data):
    app = lecture_app(no_course_data)
    app.rig_select.value = "desk-lamp"
    app.ik.targets.set_targets(reachable_targets(app.ik.view.rig))
    app.race.iterations.value = 30
    assert app.race.result.layout.display == "none"
    app.race.button.click()
    runs = app.race.runs
    assert [run.solver.split(" (")[0] for run in runs] == [
        "projected gradient descent", "Gauss-Newton", "Levenberg-Marquardt", "IPOPT"]
    ipopt = runs[-1].energy
    assert all(ipopt <= run.energy + 1e-9 for run in runs[:3]), [run.energy for run in runs]
    assert app.race.result.layout.display is None
    assert app.race.table.value.count("<tr>") == 5 and app.race.plot.value.startswith("<svg")
    assert "move them in the IK tab" not in app.race.table.value


def test_a_race_to_targets_already_reached_says_so(no_course_data):
    app = lecture_app(no_course_data)
    app.rig_select.value = "desk-lamp"            # targets still on the rest pose's effectors
    app.race.iterations.value = 2
    app.race.race()
    assert "move them in the IK tab" in app.race.table.value


def test_an_unreadable_course_rig_is_listed_with_its_reason(tmp_path, monkeypatch):
    monkeypatch.delenv("KINLIB_COURSE_DATA", raising=False)
    (tmp_path / "broken.json").write_text('{"bones": "not a list"}')
    app = lecture_app(tmp_path)
    entry = next(entry for entry in app.entries if entry.key == "course/broken")
    assert entry.rig is None and "broken.json" in entry.error
    assert "unreadable" in entry.label and "broken.json: unreadable" in app.message.value
    app.rig_select.value = "course/broken"
    assert app.tabs.children == () and app.pose is None and app.tabs.layout.display == "none"
    assert "choose another rig" in app.message.value
    app.rig_select.value = "hand"
    assert len(app.tabs.children) == 4 and app.tabs.layout.display is None


def test_a_course_data_argument_that_is_not_a_folder_is_refused_by_name(tmp_path):
    with pytest.raises(ValueError, match="course_data: .*nowhere.* is not a folder"):
        lecture_app(tmp_path / "nowhere")


def test_a_course_data_variable_naming_no_folder_is_said_on_the_page(tmp_path, monkeypatch):
    monkeypatch.setenv("KINLIB_COURSE_DATA", str(tmp_path / "nowhere"))
    entries, note = rig_menu()
    assert [entry.key for entry in entries] == list(kinlib.BUNDLED_RIGS)
    assert "KINLIB_COURSE_DATA" in note and "nowhere" in note
    app = lecture_app()
    assert "KINLIB_COURSE_DATA" in app.message.value


def test_a_folder_without_rigs_is_said_on_the_page(no_course_data):
    app = lecture_app(no_course_data)
    assert "no rig files" in app.message.value


def test_dom_hooks_for_the_browser_tests(no_course_data):
    app = lecture_app(no_course_data)
    app.rig_select.value = "hand"
    assert "kin-rig-select" in app.rig_select._dom_classes
    assert "kin-tabs" in app.tabs._dom_classes
    for tab in (app.pose, app.keyframes, app.ik):
        assert "kin-view" in tab.view.widget._dom_classes
    assert "kin-play" in app.keyframes.player.play._dom_classes
    assert "kin-ik-status" in app.ik.status._dom_classes
    assert "kin-race" in app.race.button._dom_classes
    assert "kin-race-result" in app.race.result._dom_classes


def test_the_lecture_page_runs_headless_and_shows_the_app(tmp_path, monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("MPLCONFIGDIR", str(tmp_path))
    notebook = nbformat.read(LECTURE_PAGE, as_version=4)
    NotebookClient(notebook, timeout=120, kernel_name="python3",
                   resources={"metadata": {"path": str(LECTURE_PAGE.parent)}}).execute()
    outputs = [o for c in notebook.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert [o for o in outputs if o.output_type == "error"] == []
    assert any("application/vnd.jupyter.widget-view+json" in o.get("data", {}) for o in outputs)


def test_the_header_toggles_the_floor_grid_axes_and_the_controls(no_course_data):
    app = lecture_app(no_course_data)
    views = [app.pose.view, app.keyframes.view, app.ik.view]
    assert not any(view.grid.visible or view.axes.visible for view in views)
    app.grid.value = app.axes.value = True
    assert all(view.grid.visible and view.axes.visible for view in views)
    app.rig_select.value = "desk-lamp"                 # the new rig's views follow the toggles
    assert app.pose.view.grid.visible and app.ik.view.axes.visible
    app.show_controls.value = False
    assert "kin-hide-controls" in app._dom_classes
    app.show_controls.value = True
    assert "kin-hide-controls" not in app._dom_classes


def test_a_rig_without_keyframes_says_so_on_the_keyframes_tab(no_course_data):
    app = lecture_app(no_course_data)
    app.rig_select.value = "desk-lamp"
    assert not any(app.keyframes.view.rig.fk_anim)
    assert "no keyframes" in app.keyframes.controls.children[0].value


def test_make_demo_preheats_and_culls_and_the_lab_hides_nbgrader(tmp_path):
    import json
    from autograder.lab.lecture import serve
    command = " ".join(serve.voila_command(port=9999))
    for option in ("preheat_kernel=True", "cull_idle_timeout=", "--Voila.port=9999",
                   "extension_denylist=@jupyter/nbgrader"):
        assert option in command
    folder = serve.lab_config_dir(tmp_path)
    page = json.loads((folder / "labconfig" / "page_config.json").read_text())
    assert page["disabledExtensions"] == {"@jupyter/nbgrader": True}
    server = json.loads((folder / "jupyter_server_config.json").read_text())
    disabled = server["ServerApp"]["jpserver_extensions"]
    assert disabled and not any(disabled.values())
    assert "nbgrader.server_extensions.formgrader" in disabled
    assert "--ServerApp.port=9998" in serve.lab_command(port=9998)


def test_the_drag_and_the_race_run_the_compiled_solvers_where_there_is_a_compiler():
    import importlib

    from autograder.lab import native
    from conftest import require
    ik_tab = importlib.import_module("autograder.lab.lecture.ik_tab")     # the modules, not the
    race_tab = importlib.import_module("autograder.lab.lecture.race_tab")  # functions named alike
    require(native.available(), "no C compiler: the lecture page runs the Python solvers")
    assert ik_tab.SOLVERS["Levenberg-Marquardt"] is native.levenberg_marquardt
    assert ik_tab.SOLVERS["Gauss-Newton"] is native.gauss_newton
    assert race_tab.levenberg_marquardt is native.levenberg_marquardt
    assert race_tab.gauss_newton is native.gauss_newton
