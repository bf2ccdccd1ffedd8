"""kinlib.export_gif: GIFs of poses drawn with matplotlib, posed by the
student's functions (here the reference), and an IK session recorded by
ik_demo's history.
"""
import numpy as np
import pytest
from PIL import Image

import kinlib
import kinlib.workbook as workbook
from autograder import reference
from autograder.lab.readme_gifs import GIFS, write_gif
from conftest import REPO
from kinlib.export_gif import export_gif
from kinlib.views import ik_demo

SIZE = (120, 90)


@pytest.fixture(scope="module")
def lamp():
    return kinlib.bundled_rig("desk-lamp")


def bends(rig, degrees):
    """One pose per entry of ``degrees``: every bone bent by that much."""
    poses = np.zeros((len(degrees), 3 * len(rig.skeleton)))
    poses[:, 1::3] = np.asarray(degrees, dtype=float)[:, None]
    return poses


def frames_of(path):
    with Image.open(path) as gif:
        frames = []
        for k in range(gif.n_frames):
            gif.seek(k)
            frames.append(np.asarray(gif.convert("RGB"), dtype=int))
        return gif.size, frames


def test_the_gif_has_a_frame_per_pose_of_the_asked_size(lamp, with_reference, tmp_path):
    path = export_gif(lamp, bends(lamp, [0, 10, 20, 30]), tmp_path / "lamp.gif", fps=10, size=SIZE)
    size, frames = frames_of(path)
    assert size == SIZE and len(frames) == 4
    with Image.open(path) as gif:
        assert gif.info["duration"] == 100                 # 10 frames per second


def test_frames_differ_when_the_poses_differ_and_agree_when_they_agree(lamp, with_reference, tmp_path):
    _, moving = frames_of(export_gif(lamp, bends(lamp, [0, 25]), tmp_path / "a.gif", size=SIZE))
    assert np.abs(moving[0] - moving[1]).sum() > 0
    _, again = frames_of(export_gif(lamp, bends(lamp, [0, 25]), tmp_path / "b.gif", size=SIZE))
    assert all(np.array_equal(a, b) for a, b in zip(moving, again))   # same poses, same pictures


def test_dual_quaternion_skinning_and_no_mesh_draw_something_else(lamp, with_reference, tmp_path):
    poses = bends(lamp, [0, 40])
    _, lbs = frames_of(export_gif(lamp, poses, tmp_path / "lbs.gif", size=SIZE))
    _, dqs = frames_of(export_gif(lamp, poses, tmp_path / "dqs.gif", size=SIZE, skinning="dqs"))
    _, bones = frames_of(export_gif(lamp, poses, tmp_path / "bones.gif", size=SIZE, show_mesh=False))
    assert not np.array_equal(lbs[1], dqs[1]) and not np.array_equal(lbs[1], bones[1])


@pytest.mark.parametrize("poses, words", [
    (np.zeros((0, 12)), "poses is empty"),
    (np.zeros((3, 11)), "poses must have shape (n, 12)"),
    (np.zeros((2, 3, 4)), "poses must have shape (n, 12)"),
    ([[0.0] * 12, [0.0] * 11], "poses must be an (n, 12) array"),
    (np.full((1, 12), np.nan), "poses has NaN"),
])
def test_bad_poses_are_named(poses, words, lamp, tmp_path):
    with pytest.raises(ValueError) as error:
        export_gif(lamp, poses, tmp_path / "x.gif")
    assert words in str(error.value)


@pytest.mark.parametrize("path, words", [
    ("movie.mp4", "path must end in .gif"),
    ("missing-folder/movie.gif", "path: the folder"),
])
def test_a_bad_path_is_named(path, words, lamp, tmp_path):
    with pytest.raises(ValueError) as error:
        export_gif(lamp, bends(lamp, [0]), tmp_path / path)
    assert words in str(error.value)


@pytest.mark.parametrize("options, words", [
    ({"fps": 0}, "fps"), ({"size": (100,)}, "size"), ({"size": (4, 4)}, "size"),
    ({"skinning": "blend"}, "skinning"), ({"mesh_opacity": 0}, "mesh_opacity"), ({"zoom": 0}, "zoom"),
])
def test_bad_options_are_named(options, words, lamp, tmp_path):
    with pytest.raises(ValueError, match=words):
        export_gif(lamp, bends(lamp, [0]), tmp_path / "x.gif", **options)


def test_a_function_not_written_yet_is_named(lamp, tmp_path):
    workbook.forget()
    with pytest.raises(RuntimeError, match="forward_kinematics is not written yet"):
        export_gif(lamp, bends(lamp, [0]), tmp_path / "x.gif")
    assert not (tmp_path / "x.gif").exists()


def test_ik_demo_records_its_poses_for_a_gif(lamp, with_reference, tmp_path):
    demo = ik_demo(lamp, iterations=10)
    assert len(demo.history) == 1 and not demo.history[0].any()        # the start
    start = demo.targets.targets
    for k in range(1, 4):
        demo.targets.set_targets(start + [0.0, -0.1 * k, 0.05 * k])
    assert len(demo.history) == 4
    assert np.array_equal(demo.history[-1], demo.angles)
    assert all(np.abs(a - b).sum() > 0 for a, b in zip(demo.history, demo.history[1:]))
    size, frames = frames_of(export_gif(lamp, demo.history, tmp_path / "ik.gif", size=SIZE))
    assert size == SIZE and len(frames) == 4


# --- the README's GIFs (make gifs) -------------------------------------------------------

README_GIFS = REPO / "docs" / "gifs"


@pytest.mark.parametrize("name", sorted(GIFS))
def test_each_committed_readme_gif_regenerates_with_its_frames_and_size(name, tmp_path):
    committed = README_GIFS / name
    assert committed.is_file(), f"{committed} is missing: run make gifs and commit it"
    assert committed.stat().st_size < 1_000_000
    try:
        made = write_gif(name, tmp_path)
    finally:
        workbook.forget()
    with Image.open(committed) as old, Image.open(made) as new:
        assert (new.size, new.n_frames) == (old.size, old.n_frames)
        assert old.n_frames >= 10


def test_make_gifs_writes_every_gif_the_folder_has():
    assert sorted(p.name for p in README_GIFS.glob("*.gif")) == sorted(GIFS)
