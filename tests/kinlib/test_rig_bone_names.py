"""Bone names in a rig's JSON (``bones[i].name``): read_rig checks them, the lecture's menus show them."""
import json
import shutil

import pytest
from conftest import REPO

from autograder.lab.lecture.bone_names import bone_names
from kinlib import read_rig
from kinlib.read_rig import read_bone_names
from kinlib.rig_error import RigError

LAMP_NAMES = ("base", "lower arm", "upper arm", "head")


@pytest.fixture
def lamp(tmp_path):
    """A copy of data/desk-lamp (named bones) to edit; returns its .json and its document."""
    for suffix in ("json", "ply", "dmat"):
        shutil.copy(REPO / "data" / f"desk-lamp.{suffix}", tmp_path)
    path = tmp_path / "desk-lamp.json"
    return path, json.loads(path.read_text(encoding="utf-8"))


def test_the_generated_rigs_names_reach_the_lecture_menus():
    rig = read_rig(REPO / "data" / "desk-lamp.json")
    assert read_bone_names(rig.path) == LAMP_NAMES
    assert bone_names(rig) == ["base", "lower arm", "upper arm", "head, effector"]


def test_a_rig_file_without_names_still_reads_and_falls_back_to_bone_numbers(lamp):
    path, doc = lamp
    for bone in doc["bones"]:
        del bone["name"]
    path.write_text(json.dumps(doc), encoding="utf-8")
    rig = read_rig(path)
    assert read_bone_names(path) is None
    assert bone_names(rig) == ["bone 0 (root)", "bone 1 (child of 0)", "bone 2 (child of 1)",
                               "bone 3 (child of 2), effector"]


@pytest.mark.parametrize("edit, fragment", [
    (lambda bones: bones[2].pop("name"), "bones[2].name: missing, but bones[0] has one"),
    (lambda bones: bones[1].update(name=""), "bones[1].name: expected a non-empty text, got \"\""),
    (lambda bones: bones[1].update(name=7), "bones[1].name: expected a non-empty text, got 7"),
    (lambda bones: bones[3].update(name="head\nbase"), "bones[3].name: expected one line"),
    (lambda bones: bones[3].update(name="x" * 81), "bones[3].name: expected one line of at most 80"),
    (lambda bones: bones[3].update(name="base"), "bones[3].name: 'base' is already the name of bones[0]"),
], ids=["some-bones-unnamed", "empty", "not-text", "two-lines", "too-long", "duplicate"])
def test_a_bad_bone_name_is_a_rig_error_naming_the_file_and_the_bone(lamp, edit, fragment):
    path, doc = lamp
    edit(doc["bones"])
    path.write_text(json.dumps(doc), encoding="utf-8")
    for read in (read_rig, read_bone_names):
        with pytest.raises(RigError) as error:
            read(path)
        assert str(error.value).startswith("desk-lamp.json: ") and fragment in str(error.value)
