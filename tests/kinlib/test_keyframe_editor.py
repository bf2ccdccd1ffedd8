"""KeyframeEditor, in the kernel only (no browser): the keys, the curve it
plots, the interpolations it is given, and its messages for bad input.
"""
import numpy as np
import pytest

import kinlib
import kinlib.workbook as workbook
from autograder import reference
from autograder.lab.interpolation import kochanek_bartels
from kinlib.views import KeyframeEditor, linear_interpolation
from kinlib.views.keyframe_editor import TCB, keys_from_rig

INTERPOLATIONS = {"linear": linear_interpolation, "Catmull-Rom": "catmull_rom_interpolation",
                  TCB: kochanek_bartels}


@pytest.fixture(scope="module")
def arm():
    return kinlib.bundled_rig("robot-arm")


def editor_of(rig, **options):
    options.setdefault("interpolations", INTERPOLATIONS)
    return KeyframeEditor(rig, show_view=False, **options)


def three_keys(rig):
    """Keys at 0, 1 and 2.5 s that move bone 2's bend: 0, 40, -20 degrees."""
    poses = np.zeros((3, 3 * len(rig.skeleton)))
    poses[:, 3 * 2 + 1] = [0.0, 40.0, -20.0]
    return list(zip([0.0, 1.0, 2.5], poses))


def test_default_keys_are_the_rigs_animation_at_every_key_time(arm):
    keys = keys_from_rig(arm)
    times = sorted({t for bone_keys in arm.fk_anim for t, _ in bone_keys})
    assert [t for t, _ in keys] == pytest.approx(times)
    for b, bone_keys in enumerate(arm.fk_anim):
        for t, angles in bone_keys:
            pose = next(p for key_time, p in keys if key_time == pytest.approx(t))
            assert pose[3 * b:3 * b + 3] == pytest.approx(angles)


def test_adding_a_key_adds_it_and_its_dot_and_changes_the_curve(arm, with_reference):
    editor = editor_of(arm, keyframes=three_keys(arm), bone=2, angle=1)
    editor.method.value = "Catmull-Rom"
    before = editor.curve_values.copy()
    editor.time_slider.value = 1.75
    editor.pose_sliders.sliders[3 * 2 + 1].value = 60.0     # pose the bend, then key it
    editor.add_button.click()
    assert [t for t, _ in editor.keys] == [0.0, 1.0, 1.75, 2.5]
    assert editor.keys[2][1][3 * 2 + 1] == 60.0
    assert editor.key_list.value == 2
    assert list(editor.key_times) == [0.0, 1.0, 1.75, 2.5] and editor.key_values[2] == 60.0
    assert not np.allclose(editor.curve_values, before)
    at_new_key = np.interp(1.75, editor.curve_times, editor.curve_values)
    assert at_new_key == pytest.approx(60.0, abs=1.0)          # the curve goes through it
    assert editor.message == ""


def test_adding_a_key_at_an_existing_time_replaces_its_pose(arm, with_reference):
    editor = editor_of(arm, keyframes=three_keys(arm))
    pose = np.full(3 * len(arm.skeleton), 5.0)
    editor.add_key(1.0, pose)
    assert len(editor.keys) == 3 and editor.keys[1][1] == pytest.approx(pose)


def test_moving_a_key_moves_its_dot_and_the_curve(arm, with_reference):
    editor = editor_of(arm, keyframes=three_keys(arm), bone=2, angle=1)
    before = editor.curve_values.copy()
    editor.key_list.value = 1
    assert editor.key_time.value == 1.0 and editor.time == 1.0   # selecting goes to the key
    editor.key_time.value = 2.0
    editor.move_button.click()
    assert [t for t, _ in editor.keys] == [0.0, 2.0, 2.5]
    assert list(editor.key_times) == [0.0, 2.0, 2.5] and editor.key_values[1] == 40.0
    assert not np.allclose(editor.curve_values, before)
    assert np.interp(2.0, editor.curve_times, editor.curve_values) == pytest.approx(40.0, abs=1.0)


def test_deleting_a_key_removes_it_and_changes_the_curve(arm, with_reference):
    editor = editor_of(arm, keyframes=three_keys(arm), bone=2, angle=1)
    before = editor.curve_values.copy()
    editor.key_list.value = 2
    editor.delete_button.click()
    assert [t for t, _ in editor.keys] == [0.0, 1.0]
    assert not np.allclose(editor.curve_values, before)
    assert editor.curve_values[-1] == pytest.approx(40.0)       # held after the last key


def test_the_only_key_cannot_be_deleted(arm, with_reference):
    editor = editor_of(arm, keyframes=three_keys(arm)[:1])
    assert not editor.delete_key(0)
    assert len(editor.keys) == 1 and "only key" in editor.message


def test_tcb_at_zero_gives_the_catmull_rom_curve(arm, with_reference):
    editor = editor_of(arm)                      # the arm's own animation
    editor.method.value = "Catmull-Rom"
    catmull_rom = editor.curve_values.copy()
    keys = editor.bone_keys(editor.curve_bone.value)
    angle = editor.curve_angle.value
    expected = [reference.catmull_rom_interpolation(keys, t)[angle] for t in editor.curve_times]
    assert catmull_rom == pytest.approx(expected, abs=1e-9)
    editor.method.value = TCB
    assert editor.tension.value == editor.continuity.value == editor.bias.value == 0
    assert editor.curve_values == pytest.approx(catmull_rom, abs=1e-9)


def test_choosing_the_plotted_bone_shows_its_pose_sliders(arm, with_reference):
    editor = editor_of(arm, bone=2)
    assert editor.pose_sliders.bone_selector.value == 2
    editor.curve_bone.value = 5
    assert editor.pose_sliders.bone_selector.value == 5
    assert list(editor.key_values) == [pose[3 * 5 + editor.curve_angle.value] for _, pose in editor.keys]


def test_tcb_sliders_show_only_for_kochanek_bartels(arm, with_reference):
    editor = editor_of(arm)
    assert editor._tcb_box.layout.display == "none"
    editor.method.value = TCB
    assert editor._tcb_box.layout.display is None


@pytest.mark.parametrize("slider", ["tension", "continuity", "bias"])
def test_changing_a_tcb_slider_changes_the_curve_and_it_keeps_the_keys(slider, arm, with_reference):
    editor = editor_of(arm, keyframes=three_keys(arm), bone=2, angle=1)
    editor.method.value = TCB
    before = editor.curve_values.copy()
    getattr(editor, slider).value = 0.5
    assert np.abs(editor.curve_values - before).max() > 0.5
    for t, value in zip(editor.key_times, editor.key_values):   # still through every key
        assert np.interp(t, editor.curve_times, editor.curve_values) == pytest.approx(value, abs=1.0)
    keys = editor.bone_keys(2)
    arguments = {name: getattr(editor, name).value for name in ("tension", "continuity", "bias")}
    expected = [kochanek_bartels(keys, t, **arguments)[1] for t in editor.curve_times]
    assert editor.curve_values == pytest.approx(expected, abs=1e-9)


def test_the_time_poses_the_view_with_the_chosen_interpolation(arm, with_reference):
    editor = KeyframeEditor(arm, interpolations=INTERPOLATIONS)
    editor.method.value = "Catmull-Rom"
    editor.time_slider.value = 2.3
    expected = np.array([angles for keys in (editor.bone_keys(b) for b in range(len(arm.skeleton)))
                         for angles in [reference.catmull_rom_interpolation(keys, 2.3)]]).reshape(-1)
    assert editor.frame_angles == pytest.approx(expected)
    assert editor.pose_sliders.angles == pytest.approx(np.clip(
        expected, [s.min for s in editor.pose_sliders.sliders], [s.max for s in editor.pose_sliders.sliders]))
    T = reference.forward_kinematics(reference.copy_skeleton_at(arm.skeleton, expected))
    assert editor.view.transforms == pytest.approx(T)
    editor.play.value = 20                                   # one second at 20 frames per second
    assert editor.time == pytest.approx(1.0)


def test_duplicate_key_times_are_refused_with_a_clear_message(arm, with_reference):
    keys = three_keys(arm)
    with pytest.raises(ValueError, match=r"keyframes has two keys at the same time \(t = 1 s\)"):
        editor_of(arm, keyframes=keys + [(1.0, keys[0][1])])
    editor = editor_of(arm, keyframes=keys)
    assert not editor.move_key(0, 2.5)
    assert "already a key at t = 2.5 s" in editor.message
    assert [t for t, _ in editor.keys] == [0.0, 1.0, 2.5]


def test_fewer_than_two_keys_for_catmull_rom_is_a_message_and_a_constant(arm, with_reference):
    editor = editor_of(arm, keyframes=three_keys(arm)[1:2], bone=2, angle=1)
    editor.method.value = "Catmull-Rom"
    assert "Catmull-Rom needs at least 2 keys" in editor.message
    assert editor.curve_values == pytest.approx(np.full(len(editor.curve_times), 40.0))
    editor.add_key(2.0, np.zeros(3 * len(arm.skeleton)))
    assert editor.message == ""


@pytest.mark.parametrize("keyframes, words", [
    ([], "keyframes is empty"),
    ([(0.0, [1, 2, 3])], "keyframes[0]: the pose must have 21"),
    ([(-1.0, np.zeros(21))], "keyframes[0]: time must be >= 0"),
    ([0.5], "keyframes[0] must be a pair"),
])
def test_malformed_keyframes_name_the_argument(keyframes, words, arm):
    with pytest.raises(ValueError) as error:
        editor_of(arm, keyframes=keyframes)
    assert words in str(error.value)


def test_bad_interpolations_name_the_argument(arm):
    with pytest.raises(ValueError, match="interpolations"):
        editor_of(arm, interpolations={"broken": 3})


def test_a_failing_or_missing_interpolation_is_a_message_and_the_editor_goes_on(arm, with_reference):
    def broken(keyframes, t):
        raise ZeroDivisionError("oops")

    editor = editor_of(arm, keyframes=three_keys(arm), bone=2, angle=1,
                       interpolations={"linear": linear_interpolation, "mine": broken,
                                       "Catmull-Rom": "catmull_rom_interpolation"})
    editor.method.value = "mine"
    assert "mine raised ZeroDivisionError: oops" in editor.message
    assert np.isnan(editor.curve_values).all()
    workbook.forget("catmull_rom_interpolation")
    editor.method.value = "Catmull-Rom"
    assert "catmull_rom_interpolation is not written yet" in editor.message
    assert "04-keyframes" in editor.message
    editor.time_slider.value = 1.0                       # still poses: the first key's pose
    assert editor.frame_angles == pytest.approx(editor.keys[0][1])
    editor.method.value = "linear"
    assert editor.message == ""
    assert editor.curve_values == pytest.approx(np.interp(editor.curve_times, [0, 1, 2.5], [0, 40, -20]))


def test_every_change_redraws_the_plot(arm, with_reference):
    editor = editor_of(arm, keyframes=three_keys(arm), bone=2, angle=1)
    shown = lambda: editor.plot.outputs[0]["data"]["image/png"]     # noqa: E731
    assert len(editor.plot.outputs) == 1
    seen = {shown()}
    for change in (lambda: editor.add_key(2.0, np.zeros(21)), lambda: editor.move_key(3, 3.0),
                   lambda: editor.delete_key(1), lambda: setattr(editor.method, "value", TCB),
                   lambda: setattr(editor.tension, "value", 0.7),
                   lambda: setattr(editor.curve_angle, "value", 0)):
        change()
        assert len(editor.plot.outputs) == 1 and shown() not in seen
        seen.add(shown())


def test_sample_gives_the_animation_frame_by_frame(arm, with_reference):
    editor = editor_of(arm, keyframes=three_keys(arm), fps=10)
    frames = editor.sample()
    assert frames.shape == (26, 21)
    assert frames[0] == pytest.approx(editor.keys[0][1]) and frames[-1] == pytest.approx(editor.keys[-1][1])


def test_add_key_at_a_time_that_has_a_key_says_it_replaces_it(arm, with_reference):
    """Issue 27, spot 5: "add key" at an occupied time replaced the key without a word."""
    editor = editor_of(arm, keyframes=three_keys(arm), bone=2, angle=1)
    editor.time_slider.value = 1.5
    assert editor.add_button.description == "add key"
    editor.time_slider.value = 1.0                          # on the key at 1 s
    assert editor.add_button.description == "replace key" and "replace" in editor.add_button.tooltip
    editor.pose_sliders.sliders[3 * 2 + 1].value = 55.0
    editor.add_button.click()
    assert [t for t, _ in editor.keys] == [0.0, 1.0, 2.5] and editor.keys[1][1][3 * 2 + 1] == 55.0
    assert "add key: replaced the key at t = 1 s" in editor.message
    editor.time_slider.value = 1.5                          # elsewhere: the note is gone
    assert editor.message == "" and editor.add_button.description == "add key"
    editor.add_button.click()                               # a new key says nothing
    assert len(editor.keys) == 4 and editor.message == ""
