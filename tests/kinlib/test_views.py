"""kinlib.views, in the kernel only (no browser): the widgets build for every
bundled rig, move their pythreejs objects as the reference says, and keep
working (with a message) when a student function is missing or fails.
"""
import re
import subprocess
import sys
import time

import nbformat
import numpy as np
import pytest
from nbclient import NotebookClient

import kinlib
import kinlib.workbook as workbook
from autograder import reference
from conftest import REPO
from kinlib.views import (IKTargets, KeyframePlayer, PoseSliders, RigView, animation_demo,
                          linear_interpolation, rig_demo, set_angles, slider_range)
from kinlib.views.geometry import from_three_matrix
from kinlib.views.posing import rigid_skinning, strongest_bone

WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"


@pytest.fixture(scope="module")
def rigs():
    return {name: kinlib.bundled_rig(name) for name in kinlib.BUNDLED_RIGS}


@pytest.fixture
def nothing_written():
    workbook.forget()
    yield
    workbook.forget()


def random_pose(rig, seed=0):
    """Angles within the joint limits (and within ±60 where there are none)."""
    rng = np.random.default_rng(seed)
    low = np.concatenate([np.maximum(b.xzx_min, -60) for b in rig.skeleton])
    high = np.concatenate([np.minimum(b.xzx_max, 60) for b in rig.skeleton])
    return rng.uniform(low, high)


def expected_pose(rig, A):
    posed = reference.copy_skeleton_at(rig.skeleton, A)
    T = reference.forward_kinematics(posed)
    return posed, T


def tiny_rig():
    """Two bones without limits, no weights, no effectors, no animation."""
    bones = [kinlib.Bone(-1, -1, np.eye(4), 1.0),
             kinlib.Bone(0, -1, np.array([[1, 0, 0, 1], [0, 1, 0, 0], [0, 0, 1, 0],
                                          [0, 0, 0, 1.0]]), 0.0)]
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    return kinlib.Rig(V, np.array([[0, 1, 2]]), bones, name="tiny")


# --- every piece builds -----------------------------------------------------------

@pytest.mark.parametrize("name", kinlib.BUNDLED_RIGS)
def test_every_piece_builds_and_shows_for_every_bundled_rig(name, rigs, with_reference):
    rig = rigs[name]
    view = RigView(rig)
    sliders = PoseSliders(rig, view.show_pose)
    player = KeyframePlayer(rig, view.show_pose)
    targets = IKTargets(rig, view)
    for piece in (view, sliders, player, targets):
        assert WIDGET_VIEW in piece._repr_mimebundle_()
    assert len(sliders.sliders) == 3 * len(rig.skeleton)
    assert len(targets.targets) == len(rig.ik_constraints)
    view.show_pose(random_pose(rig))
    assert view.message == ""
    player.refresh()
    if rig.duration > 0:
        assert player.message == ""
    for demo in (rig_demo(rig), animation_demo(rig)):
        assert WIDGET_VIEW in demo._repr_mimebundle_()
        assert demo.view.message == ""


def test_a_rig_without_weights_effectors_or_limits_works(with_reference):
    rig = tiny_rig()
    demo = rig_demo(rig)
    slider = demo.sliders.sliders[3 + 1]            # bone 1, bend: no limits
    assert (slider.min, slider.max) == (-180, 180) and not slider.disabled
    slider.value = 30
    assert "no skinning weights" in demo.view.message
    assert IKTargets(rig, demo.view).targets.shape == (0, 3)
    assert "no keyframes" in KeyframePlayer(rig).message
    RigView(rig, show_mesh=False, colour="plain").show_pose(np.zeros(6))
    with pytest.raises(ValueError):
        RigView(rig, colour="rainbow")


# --- RigView moves the kernel-side objects ------------------------------------------

@pytest.mark.parametrize("name", ["hand", "tentacle", "robot-arm"])
def test_show_pose_moves_mesh_bones_and_effectors_like_the_reference(name, rigs, with_reference):
    rig = rigs[name]
    view = RigView(rig)
    rest_positions = view._position.array.copy()
    assert np.allclose(rest_positions, rig.V, atol=1e-6)
    A = random_pose(rig, seed=1)
    view.show_pose(A)
    posed, T = expected_pose(rig, A)

    U = reference.linear_blend_skinning(rig.V, posed, T, rig.W)
    shown = view._position.array
    assert shown.dtype == np.float32 and shown.shape == rig.V.shape
    assert not np.allclose(shown, rest_positions)
    assert np.allclose(shown, U, atol=1e-6)
    assert np.allclose(np.linalg.norm(view._normal.array, axis=1), 1, atol=1e-4)
    for bone, pyramid, T_b in zip(rig.skeleton, view.bone_meshes, T):
        assert pyramid.matrixAutoUpdate is False
        assert np.allclose(from_three_matrix(pyramid.matrix), T_b @ bone.rest_T, atol=1e-12)
    tips = reference.transformed_tips(posed, rig.ik_constraints).reshape(-1, 3)
    assert np.allclose(np.reshape([dot.position for dot in view.effector_dots], (-1, 3)), tips)
    assert np.allclose(view.effectors, tips)

    view.show_rest()
    assert np.allclose(view._position.array, rig.V, atol=1e-6)
    assert np.allclose(from_three_matrix(view.bone_meshes[-1].matrix), rig.skeleton[-1].rest_T)


def test_set_targets_shows_dots_and_lines_from_effectors(rigs, with_reference):
    rig = rigs["hand"]
    view = RigView(rig)
    assert not any(dot.visible for dot in view.target_dots) and not view.target_lines.visible
    targets = view.effectors + 0.01
    view.set_targets(targets)
    assert all(dot.visible for dot in view.target_dots)
    ends = view.target_lines.geometry.attributes["position"].array
    assert np.allclose(ends[0::2], view.effectors) and np.allclose(ends[1::2], targets)
    view.show_pose(random_pose(rig))                 # the lines follow the effectors
    assert np.allclose(view.target_lines.geometry.attributes["position"].array[0::2],
                       view.effectors, atol=1e-6)
    with pytest.raises(ValueError, match="5 effectors"):
        view.set_targets(np.zeros((2, 3)))
    view.set_targets(None)
    assert not view.target_lines.visible


def test_weight_colours_blend_a_distinct_colour_per_column(rigs):
    rig = rigs["hand"]
    view = RigView(rig)
    colours = view.mesh.geometry.attributes["color"].array
    palette = kinlib.views.palette(rig.W.shape[1])
    assert len({tuple(np.round(c, 3)) for c in palette}) == rig.W.shape[1]
    full = rig.W.sum(axis=1) > 0.999
    assert np.allclose(colours[full], np.clip(rig.W[full] @ palette, 0, 1), atol=1e-5)
    plain = RigView(rig, colour="plain").mesh.geometry.attributes["color"].array
    assert np.ptp(plain, axis=0).max() == 0


# --- missing and failing student functions ------------------------------------------

def test_with_nothing_written_the_view_names_the_notebook_and_shows_rest(rigs, nothing_written):
    rig = rigs["hand"]
    demo = rig_demo(rig)
    view = demo.view
    assert "03-forward-kinematics.ipynb" in view.message
    assert "03-forward-kinematics.ipynb" in view.label.value
    demo.sliders.sliders[1].value = 30                    # does not raise
    assert "03-forward-kinematics.ipynb" in view.message
    assert np.allclose(view._position.array, rig.V, atol=1e-6)
    for bone, pyramid in zip(rig.skeleton, view.bone_meshes):
        assert np.allclose(from_three_matrix(pyramid.matrix), bone.rest_T)
    player = animation_demo(rig).player
    player.time_slider.value = 1.0
    assert "04-keyframes.ipynb" in player.message
    assert np.allclose(player.angles, np.concatenate([b.xzx for b in rig.skeleton]))


def test_without_skinning_the_mesh_moves_rigidly_and_says_so(rigs, nothing_written):
    rig = rigs["hand"]
    workbook.use({name: getattr(reference, name) for name in
                  ("euler_angles_to_transform", "forward_kinematics")})   # no tips, no LBS
    view = RigView(rig)
    A = random_pose(rig, seed=2)
    view.show_pose(A)
    assert "05-skinning.ipynb" in view.message and "rigidly" in view.message
    assert "transformed_tips" in view.message
    posed, T = expected_pose(rig, A)
    rigid = rigid_skinning(rig.V, T, strongest_bone(rig.skeleton, rig.W))
    assert np.allclose(view._position.array, rigid, atol=1e-6)
    tips = reference.transformed_tips(posed, rig.ik_constraints).reshape(-1, 3)
    assert np.allclose(view.effectors, tips)


def test_a_function_that_raises_shows_its_error_and_the_view_goes_on(rigs, with_reference):
    rig = rigs["tentacle"]

    def forward_kinematics(skeleton):
        raise ValueError("my bones are tangled")

    workbook.use({"forward_kinematics": forward_kinematics})
    view = RigView(rig)
    view.show_pose(random_pose(rig))
    assert "forward_kinematics raised ValueError: my bones are tangled" in view.message
    assert "my bones are tangled" in view.label.value
    assert np.allclose(view._position.array, rig.V, atol=1e-6)

    workbook.use({"forward_kinematics": lambda skeleton: np.eye(4)})      # wrong shape
    view.show_pose(random_pose(rig))
    assert "shape (4, 4), expected (24, 4, 4)" in view.message

    workbook.use(reference)

    def linear_blend_skinning(V, skeleton, T, W):
        raise ValueError("weights?")

    workbook.use({"linear_blend_skinning": linear_blend_skinning})
    view.show_pose(random_pose(rig))
    assert "linear_blend_skinning raised ValueError: weights?" in view.message
    view.show_pose(np.zeros(5))                                         # wrong length
    assert "expected 3 angles per bone = 72" in view.message


def test_student_functions_get_copies_so_the_rig_stays_intact(rigs, with_reference):
    rig = kinlib.bundled_rig("hand")
    V, W = rig.V.copy(), rig.W.copy()

    def linear_blend_skinning(V, skeleton, T, W):
        V += 1.0                         # a student's in-place slip
        W *= 0
        return V

    workbook.use({"linear_blend_skinning": linear_blend_skinning})
    view = RigView(rig)
    view.show_pose(random_pose(rig))
    view.show_pose(random_pose(rig))
    assert np.array_equal(rig.V, V) and np.array_equal(rig.W, W)


# --- PoseSliders --------------------------------------------------------------------

def test_moving_a_slider_calls_on_change_with_angles_inside_the_limits(rigs):
    rig = rigs["hand"]
    calls = []
    sliders = PoseSliders(rig, calls.append)
    bend = sliders.sliders[1]                         # bone 0, θ2: limits [-60, 70]
    assert (bend.min, bend.max) == (-60, 70) and bend.continuous_update
    bend.value = 1000
    assert len(calls) == 1 and calls[-1][1] == 70
    bend.value = -1000
    assert calls[-1][1] == -60
    assert sliders.sliders[2].disabled                # θ3 of bone 0 is fixed at 0
    for angles in calls:
        low = np.concatenate([b.xzx_min for b in rig.skeleton])
        high = np.concatenate([b.xzx_max for b in rig.skeleton])
        assert np.all(low <= angles) and np.all(angles <= high)
    assert np.array_equal(sliders.angles, calls[-1])

    sliders.bone_selector.value = 7
    assert sliders._slider_box.children[0].children == tuple(sliders.sliders[21:24])
    sliders.mode.value = "rest"
    assert sliders.showing_rest and len(calls) == 3
    sliders.sliders[22].value = 10                    # a slider brings back FK, one call
    assert not sliders.showing_rest and len(calls) == 4 and calls[-1][22] == 10
    sliders.reset_button.click()
    assert len(calls) == 5 and np.array_equal(calls[-1], np.zeros(60))


def test_set_angles_poses_in_place_so_it_is_no_answer_to_copy_skeleton_at(rigs):
    rig = rigs["tentacle"]
    A = random_pose(rig)
    bones = [bone.copy() for bone in rig.skeleton]
    assert set_angles(bones, A) is None   # re-exported as copy_skeleton_at it returns nothing
    assert bones == reference.copy_skeleton_at(rig.skeleton, A)
    assert not any(np.shares_memory(bone.xzx, A) for bone in bones)
    before = [bone.xzx.copy() for bone in bones]
    with pytest.raises(ValueError):
        set_angles(bones, A[:-1])
    assert all(np.array_equal(bone.xzx, old) for bone, old in zip(bones, before))


def test_slider_ranges():
    assert slider_range(-np.inf, np.inf) == (-180, 180)
    assert slider_range(-np.inf, 30) == (-180, 30)
    assert slider_range(200, np.inf) == (200, 560)
    assert slider_range(5, 5) == (5, 5)


def test_rig_demo_sliders_drive_the_view(rigs, with_reference):
    rig = rigs["desk-lamp"]
    demo = rig_demo(rig)
    demo.sliders.sliders[4].value = 30                # bone 1 bends
    A = demo.sliders.angles
    posed, T = expected_pose(rig, A)
    assert np.allclose(from_three_matrix(demo.view.bone_meshes[2].matrix),
                       T[2] @ rig.skeleton[2].rest_T)
    demo.sliders.mode.value = "rest"
    assert np.allclose(from_three_matrix(demo.view.bone_meshes[2].matrix), rig.skeleton[2].rest_T)


# --- KeyframePlayer -------------------------------------------------------------------

@pytest.mark.parametrize("name", ["hand", "tentacle", "robot-arm"])
def test_the_players_time_gives_the_reference_catmull_rom_angles(name, rigs, with_reference):
    rig = rigs[name]
    frames = []
    player = KeyframePlayer(rig, frames.append)
    for t in (0.37, rig.duration / 2, rig.duration):
        player.time_slider.value = t
        expected = np.concatenate([
            reference.catmull_rom_interpolation(keys, t) if keys else bone.xzx
            for bone, keys in zip(rig.skeleton, rig.fk_anim)])
        assert np.allclose(frames[-1], expected, atol=1e-12)
    player.play.value = 13                             # a tick of Play moves the time
    assert player.time == pytest.approx(13 / player.fps)
    assert np.allclose(frames[-1], player.angles_at(13 / player.fps))
    assert np.allclose(player.angles_at(rig.duration + 0.37), player.angles_at(0.37))  # loops

    player.method.value = "linear"
    player.time_slider.value = 0.37
    expected = np.concatenate([linear_interpolation(keys, 0.37) if keys else bone.xzx
                               for bone, keys in zip(rig.skeleton, rig.fk_anim)])
    assert np.allclose(frames[-1], expected)


def test_linear_interpolation():
    keys = [(0.0, np.zeros(3)), (1.0, np.array([10.0, 0, -4])), (3.0, np.array([0.0, 6, 0]))]
    assert np.allclose(linear_interpolation(keys, 0.5), [5, 0, -2])
    assert np.allclose(linear_interpolation(keys, 2.0), [5, 3, -2])
    assert np.allclose(linear_interpolation(keys, -1), 0)
    assert np.allclose(linear_interpolation(keys, 9), [0, 6, 0])
    with pytest.raises(ValueError):
        linear_interpolation([], 0.0)


def test_a_failing_interpolation_is_reported_and_the_bones_hold_still(rigs, with_reference):
    rig = rigs["tentacle"]

    def catmull_rom_interpolation(keyframes, t):
        raise ValueError("no tangents")

    workbook.use({"catmull_rom_interpolation": catmull_rom_interpolation})
    demo = animation_demo(rig)
    demo.player.time_slider.value = 1.5
    assert "catmull_rom_interpolation raised ValueError: no tangents" in demo.player.message
    assert demo.view.message == ""


# --- IKTargets --------------------------------------------------------------------------

def test_ik_target_sliders_call_on_move_and_redraw_the_targets(rigs, with_reference):
    rig = rigs["hand"]
    view = RigView(rig)
    moves = []
    targets = IKTargets(rig, view, moves.append)
    start = targets.targets
    assert np.allclose(start, view.effectors) and np.allclose(view.targets, start)
    targets.effector_selector.value = 2
    targets.sliders[2][1].value = start[2, 1] + 0.02
    assert len(moves) == 1 and moves[-1][2, 1] == pytest.approx(start[2, 1] + 0.02)
    assert np.allclose(np.delete(moves[-1], 2, axis=0), np.delete(start, 2, axis=0))
    assert np.allclose(view.target_dots[2].position, moves[-1][2])
    targets.reset_button.click()
    assert np.allclose(moves[-1], start)


def test_a_picker_event_moves_the_chosen_target_only_in_drag_mode(rigs, with_reference):
    rig = rigs["hand"]
    view = RigView(rig)
    moves = []
    targets = IKTargets(rig, view, moves.append)
    assert targets.picker in view.renderer.controls and targets.plane in view.rig_group.children
    targets.effector_selector.value = 3
    point = targets.targets[3] + [0.01, 0.02, -0.01]       # in the rig's coordinates
    world = tuple(point - view.centre)                     # what three.js reports

    targets.picker.point = (0.1, 0.2, 0.3)                 # drag is off: nothing happens
    assert moves == []
    targets.drag_button.value = True
    assert targets.plane.visible and not view.orbit.enabled
    assert np.allclose(targets.plane.quaternion, view.camera.quaternion)
    assert np.allclose(targets.plane.position, targets.targets[3])
    targets.picker.point = world
    assert len(moves) == 1 and np.allclose(moves[-1][3], point)
    assert np.allclose(view.target_dots[3].position, point)
    assert [s.value for s in targets.sliders[3]] == pytest.approx(point)
    targets.picker.point = (0.0, 0.0, 0.0)                 # three.js's "missed the plane"
    assert len(moves) == 1
    view.camera.quaternion = (0.0, 0.0, 0.0, 1.0)          # the camera orbits: the plane follows
    assert targets.plane.quaternion == (0.0, 0.0, 0.0, 1.0)
    targets.drag_button.value = False
    assert not targets.plane.visible and view.orbit.enabled


def test_the_camera_looks_at_the_rigs_centre(rigs):
    for rig in rigs.values():
        view = RigView(rig)
        assert np.allclose(view.rig_group.position, -view.centre)
        # three.js cameras look down their own -z axis
        x, y, z, w = view.camera.quaternion
        R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        eye = np.array(view.camera.position)
        assert np.allclose(-R[:, 2], -eye / np.linalg.norm(eye))
        assert np.allclose(R.T @ R, np.eye(3)) and R[1, 1] > 0          # upright
        assert np.allclose(view.to_rig(-view.centre), 0)


# --- cost, imports, a real kernel ---------------------------------------------------------

def test_measure_the_kernel_side_cost_of_show_pose_on_the_hand(rigs, with_reference):
    rig = rigs["hand"]
    view = RigView(rig)
    poses = [random_pose(rig, seed) for seed in range(20)]
    view.show_pose(poses[0])
    start = time.perf_counter()
    for A in poses:
        view.show_pose(A)
    per_call = (time.perf_counter() - start) / len(poses)
    print(f"\nshow_pose on the hand ({len(rig.V)} vertices, {len(rig.skeleton)} bones, "
          f"reference functions, no frontend): {1000 * per_call:.1f} ms per call")


def test_kinlib_views_does_not_import_the_autograder():
    code = "import sys, kinlib.views; print('autograder' in sys.modules)"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            cwd=REPO / "notebooks", check=True)
    assert result.stdout.strip() == "False"


def test_rig_demo_runs_in_a_kernel(tmp_path, monkeypatch):
    monkeypatch.setenv("MPLCONFIGDIR", str(tmp_path))
    monkeypatch.setenv("KINLIB_ANSWERS", str(tmp_path / "answers"))
    cells = [
        "import kinlib\nfrom kinlib.views import rig_demo, animation_demo",
        "demo = rig_demo(kinlib.bundled_rig('hand'))\ndemo",
        "assert '03-forward-kinematics.ipynb' in demo.view.message",
        "import time, numpy as np, autograder.reference, kinlib.workbook\n"
        "kinlib.workbook.use(autograder.reference)\n"
        "demo.sliders.sliders[1].value = 30\n"
        "assert demo.view.message == '', demo.view.message\n"
        "start = time.perf_counter()\n"
        "for angle in np.linspace(-50, 60, 20):\n"
        "    demo.sliders.sliders[4].value = angle\n"
        "print(f'{1000 * (time.perf_counter() - start) / 20:.1f} ms per slider move')",
        "animation_demo(kinlib.bundled_rig('tentacle'))",
    ]
    notebook = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(c) for c in cells])
    NotebookClient(notebook, timeout=60, kernel_name="python3",
                   resources={"metadata": {"path": str(REPO)}}).execute()
    outputs = [o for cell in notebook.cells for o in cell.get("outputs", [])]
    assert [o for o in outputs if o.output_type == "error"] == []
    assert sum(WIDGET_VIEW in o.get("data", {}) for o in outputs) == 2
    timing = [o.text for o in outputs if o.output_type == "stream"]
    print("\nin a kernel (reference, hand, FK + LBS + tips + comm messages):", *timing)


def test_rig_demo_switches_between_the_students_lbs_and_kinlibs_dqs():
    import kinlib.workbook as workbook
    from autograder import reference
    from kinlib.dual_quaternion_skinning import dual_quaternion_skinning
    from kinlib.views import rig_demo
    from kinlib.views.posing import set_angles

    workbook.use(reference)
    try:
        rig = kinlib.bundled_rig("tentacle")
        demo = rig_demo(rig)
        demo.sliders.set_angles(np.tile([30.0, 20.0, 0.0], len(rig.skeleton)))  # within the limits
        lbs = np.array(demo.view.mesh.geometry.attributes["position"].array, dtype=float)
        demo.skinning.value = "dqs"
        dqs = np.array(demo.view.mesh.geometry.attributes["position"].array, dtype=float)
        posed = [bone.copy() for bone in rig.skeleton]
        set_angles(posed, demo.sliders.angles)
        expected = dual_quaternion_skinning(rig.V, posed, reference.forward_kinematics(posed), rig.W)
        assert np.allclose(dqs, expected, atol=1e-5)          # float32 in the buffer
        assert np.abs(dqs - lbs).max() > 1e-4                 # the two skinnings differ
    finally:
        workbook.forget()


# --- the Euler demo: its axes, its neutral label, and what 02's text says of it (issue 27, spot 2) ---

def test_the_euler_demo_draws_the_axes_and_the_x_y_plane_with_neutral_labels(with_reference):
    import pythreejs as three
    from kinlib.views.colours import message_html
    from kinlib.views.demos import LABEL_COLOUR, euler_demo

    demo = euler_demo()
    parts = demo.view.rig_group.children
    assert any(isinstance(part, three.AxesHelper) for part in parts)
    [grid] = [part for part in parts if isinstance(part, three.GridHelper)]
    s = np.sqrt(0.5)
    assert np.allclose(grid.quaternion, (s, 0, 0, s))      # the x-z grid turned into the x-y plane
    letters = [part for part in parts if isinstance(part, three.Sprite)]
    assert sorted(sprite.material.map.string for sprite in letters) == ["x", "y", "z"]
    assert all(sprite.material.map.color == LABEL_COLOUR for sprite in letters)
    red = message_html("x").split("color:")[1].split(";")[0]
    assert demo.view.message == "" and red not in demo.formula.value
    assert f"color:{LABEL_COLOUR}" in demo.formula.value and "R = Rx(0°) Rz(0°) Rx(0°)" in demo.formula.value
    assert LABEL_COLOUR[1:3] == LABEL_COLOUR[3:5] == LABEL_COLOUR[5:7]    # a grey


def _tip_after(demo, angles):
    for slider, value in zip(demo.sliders, angles):
        slider.value = value
    return demo.view.effectors[0]


def test_what_notebook_02_says_of_the_two_orders_is_what_the_demo_shows(with_reference):
    """02's text: with (90, 45, 0) the tip stays in the x-y plane, with (0, 45, 90) it leaves it."""
    from kinlib.views import euler_demo

    source = (REPO / "notebooks" / "text" / "02-bones-and-euler-angles.txt").read_text()
    stays, leaves = [tuple(float(a) for a in triple.split(","))
                     for triple in re.findall(r"Try \$\(([^)]*)\)\$ and then \$\(([^)]*)\)\$", source)[0]]
    assert "on the grid" in source and "leaves the\nx-y plane" in source
    demo = euler_demo()
    assert abs(_tip_after(demo, stays)[2]) < 1e-9 and abs(_tip_after(demo, leaves)[2]) > 0.5
    assert f"Rx({leaves[2]:g}°) Rz({leaves[1]:g}°) Rx({leaves[0]:g}°)" in demo.formula.value
    assert f"{_tip_after(demo, leaves)[2]:.2f})" in demo.formula.value     # the tip's z, printed


def test_the_euler_demo_without_the_function_says_so_in_red_and_shows_no_formula(nothing_written):
    from kinlib.views import euler_demo

    demo = euler_demo()
    assert "02-bones-and-euler-angles.ipynb" in demo.view.message and demo.formula.value == ""


# --- each pose demo opens on a bone that moves (issue 27, spot 3) -------------------------------

def _bending_moves_the_rig(rig):
    """``(bone, how far)``: the bone a demo opens on, bent 20° by its θ2 slider, moves the
    bones' tips by ``how far`` (a share of the rig's size). (Its twist may move no tip: a
    straight tentacle twisted about itself stays where it is.)"""
    demo = rig_demo(rig)
    bone = demo.sliders.bone
    slider = demo.sliders.sliders[3 * bone + 1]
    assert not slider.disabled
    before = reference.transformed_tips(
        reference.copy_skeleton_at(rig.skeleton, demo.sliders.angles), range(len(rig.skeleton)))
    slider.value = slider.value + 20 if slider.value + 20 <= slider.max else slider.value - 20
    after = reference.transformed_tips(
        reference.copy_skeleton_at(rig.skeleton, demo.sliders.angles), range(len(rig.skeleton)))
    size = np.ptp(before.reshape(-1, 3), axis=0).max()
    return bone, np.abs(after - before).max() / size


@pytest.mark.parametrize("name", kinlib.BUNDLED_RIGS)
def test_bending_the_bone_a_demo_opens_on_moves_the_rig(name, rigs, with_reference):
    bone, moved = _bending_moves_the_rig(rigs[name])
    assert moved > 0.01, f"{name}: bending bone {bone} moves the tips by {moved:.2%} of the rig"


def test_course_rigs_open_on_a_bone_that_moves_too(course_data, with_reference):
    from kinlib import read_rig
    for path in sorted(course_data.glob("*.json")):
        rig = read_rig(path, weights="optional")
        bone, moved = _bending_moves_the_rig(rig)
        assert moved > 0.01, f"{path.name}: bone {bone} moves the tips by {moved:.2%}"


def test_a_demo_opens_on_the_bone_it_is_given_and_refuses_a_bone_it_has_not(rigs, with_reference):
    demo = rig_demo(rigs["tentacle"], bone=8)
    assert demo.sliders.bone == 8 and demo.sliders._slider_box.children == (demo.sliders._bone_boxes[8],)
    with pytest.raises(ValueError, match=r"PoseSliders: bone must be a bone's index in \[0, 24\), got 24"):
        rig_demo(rigs["tentacle"], bone=24)
