"""Where the course's rigs are found: one rule (kinlib.course_data), for students and the grader."""
import ast
import os
import shutil
import subprocess
import sys

import pytest

import autograder.course_rigs
from kinlib import course_data
from kinlib.course_data import (ENVIRONMENT_VARIABLE, course_data_candidates, course_data_path,
                                course_rig_file, course_rig_missing)
from conftest import REPO


@pytest.fixture
def layout(tmp_path, monkeypatch):
    """``(release folder, shared folder)``: both candidates moved under tmp_path, empty."""
    release, shared = tmp_path / "release" / "course-data", tmp_path / "shared" / "course-data"
    monkeypatch.setattr(course_data, "RELEASE_COURSE_DATA", release)
    monkeypatch.setattr(course_data, "SHARED_COURSE_DATA", shared)
    monkeypatch.delenv(ENVIRONMENT_VARIABLE, raising=False)
    return release, shared


def _rig(folder, name="chimpanzee-hand"):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{name}.json").write_text("{}")
    return folder / f"{name}.json"


def test_the_variable_wins_over_both_folders_and_is_the_only_place_looked(layout, tmp_path, monkeypatch):
    release, shared = layout
    _rig(release), _rig(shared)
    named = tmp_path / "named"
    monkeypatch.setenv(ENVIRONMENT_VARIABLE, str(named))
    assert course_data_candidates() == [named]
    assert course_rig_file("chimpanzee-hand") is None   # set but empty: no silent fallback
    assert _rig(named) == course_rig_file("chimpanzee-hand")
    assert course_data_path() == named


def test_none_in_the_variable_leaves_the_rigs_out(layout, monkeypatch):
    _rig(layout[1])
    monkeypatch.setenv(ENVIRONMENT_VARIABLE, "none")
    assert course_rig_file("chimpanzee-hand") is None and not course_data_path().is_dir()


def test_without_the_variable_the_releases_folder_comes_before_the_shared_one(layout):
    release, shared = layout
    shared_rig = _rig(shared)
    assert course_rig_file("chimpanzee-hand") == shared_rig and course_data_path() == shared
    release_rig = _rig(release)
    assert course_rig_file("chimpanzee-hand") == release_rig and course_data_path() == release


def test_an_empty_variable_counts_as_unset(layout, monkeypatch):
    monkeypatch.setenv(ENVIRONMENT_VARIABLE, "")
    assert course_data_candidates() == list(layout)


def test_nothing_found_gives_the_last_place_looked_which_does_not_exist(layout):
    assert course_data_path() == layout[1] and not course_data_path().exists()


def test_an_unknown_rig_name_is_refused_with_the_names_allowed():
    with pytest.raises(ValueError, match="course_rig_file: name must be one of .*chimpanzee-hand"):
        course_rig_file("chimp")


def test_the_missing_message_is_one_line_naming_each_place_and_the_variable(layout, tmp_path, monkeypatch):
    message = course_rig_missing("chimpanzee-hand")
    assert "\n" not in message
    assert str(layout[0]) in message and str(layout[1]) in message
    assert f"set {ENVIRONMENT_VARIABLE}" in message and "chimpanzee-hand.json" in message
    monkeypatch.setenv(ENVIRONMENT_VARIABLE, str(tmp_path / "elsewhere"))
    named = course_rig_missing("chimpanzee-hand")
    assert f"${ENVIRONMENT_VARIABLE}={tmp_path / 'elsewhere'}" in named and str(layout[1]) not in named


def test_the_grader_uses_kinlibs_rule_not_a_copy_of_it():
    assert autograder.course_rigs.course_data_path is course_data_path
    assert autograder.course_rigs.course_data_candidates is course_data_candidates


def test_kinlib_course_data_imports_nothing_from_autograder():
    tree = ast.parse((REPO / "kinlib" / "course_data.py").read_text())
    imported = {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names}
    imported |= {node.module or "" for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    assert not any(name.split(".")[0] == "autograder" for name in imported), imported


def test_a_copy_of_kinlib_finds_the_course_data_folder_beside_it(tmp_path):
    """The real paths, not patched ones: kinlib copied into an unpacked "release"
    with ``course-data/`` beside it, far from any ../shared/course-data."""
    release = tmp_path / "somewhere" / "release"
    shutil.copytree(REPO / "kinlib", release / "kinlib", ignore=shutil.ignore_patterns("__pycache__"))
    rig = _rig(release / "course-data")
    env = {key: value for key, value in os.environ.items() if key != ENVIRONMENT_VARIABLE}
    done = subprocess.run([sys.executable, "-c", "from kinlib.course_data import course_rig_file; "
                           "print(course_rig_file('chimpanzee-hand'))"], cwd=tmp_path,
                          env={**env, "PYTHONPATH": str(release)}, capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == str(rig)
