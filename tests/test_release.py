"""make release: a student bundle without solutions that works up to the first blank."""
import json
import os
import shutil
import subprocess
import sys
import tomllib

import nbformat
import pytest
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

from autograder.grader.cases import POINTS
from autograder.grader.nbgrader_course import course_environment, run_nbgrader, write_course_config
from autograder.grader.release import build_release, find_solutions
from conftest import REPO

RELEASED = ["01-welcome", "02-bones-and-euler-angles", "03-forward-kinematics", "04-keyframes",
            "05-skinning", "06-ik-energy-and-jacobian", "07-ik-solver"]


@pytest.fixture(scope="module")
def bundle(tmp_path_factory):
    return build_release(tmp_path_factory.mktemp("release") / "bundle")


def test_bundle_has_the_notebooks_kinlib_data_and_student_files_but_no_autograder(bundle):
    assert sorted(p.stem for p in (bundle / "notebooks").glob("*.ipynb")) == RELEASED
    for name in ("kinlib/__init__.py", "kinlib/visible_cases.json", "data/hand.json",
                 "data/ik-optima.json", "README.md", "pyproject.toml", "environment.yml", "Makefile"):
        assert (bundle / name).is_file(), name
    assert not (bundle / "autograder").exists()
    assert "autograder" not in (bundle / "pyproject.toml").read_text()


def test_bundle_contains_no_solution_and_the_scan_would_find_one(bundle, tmp_path):
    assert find_solutions(bundle) == []
    # The scan is not blind: it finds every function's solution in the source notebooks ...
    leaks = find_solutions(REPO / "notebooks" / "source")
    for name in POINTS:
        assert any(name[:10] in leak or "solution lines" in leak for leak in leaks)
    assert sum("solution lines" in leak for leak in leaks) >= 10
    # ... and a solution pasted into a copy of the bundle.
    copy = shutil.copytree(bundle, tmp_path / "copy")
    reference = (REPO / "autograder" / "reference" / "forward_kinematics.py").read_text()
    (copy / "kinlib" / "helpers.py").write_text(reference)
    assert any("helpers.py" in leak for leak in find_solutions(copy))


def test_released_answer_cells_are_blank_and_tests_hidden(bundle):
    for path in sorted((bundle / "notebooks").glob("*.ipynb")):
        notebook = nbformat.read(path, as_version=4)
        for cell in notebook.cells:
            grade_id = cell.metadata.get("nbgrader", {}).get("grade_id", "")
            if grade_id.startswith("answer-"):
                assert "YOUR CODE HERE" in cell.source and "@student" in cell.source
            if grade_id.startswith("tests-"):
                assert "points(" not in cell.source


def _run(path, bundle, tmp_path, monkeypatch):
    monkeypatch.setenv("PYTHONPATH", str(bundle))   # the bundle's kinlib, not the repo's
    monkeypatch.setenv("KINLIB_ANSWERS", str(tmp_path / "my-answers"))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    notebook = nbformat.read(path, as_version=4)
    client = NotebookClient(notebook, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}})
    try:
        client.execute()
    except CellExecutionError as error:
        return notebook, str(error)
    return notebook, None


@pytest.mark.parametrize("name", RELEASED)
def test_released_notebook_runs_to_its_first_blank_and_says_where(name, bundle, tmp_path, monkeypatch):
    notebook, error = _run(bundle / "notebooks" / f"{name}.ipynb", bundle, tmp_path, monkeypatch)
    if name == "01-welcome":
        assert error is None
        return
    assert error is not None and "is not written yet: fill it in in notebooks/" in error
    failed = [c for c in notebook.cells if c.cell_type == "code"
              and any(o.output_type == "error" for o in c.get("outputs", []))]
    assert len(failed) == 1
    assert failed[0].metadata["nbgrader"]["grade_id"].startswith("check-")
    first_check = next(c for c in notebook.cells
                       if c.metadata.get("nbgrader", {}).get("grade_id", "").startswith("check-"))
    assert failed[0] is first_check
    json.dumps(notebook)  # outputs are plain JSON


def test_nbgrader_gives_the_source_full_marks_and_the_untouched_release_zero(tmp_path):
    from nbgrader.api import Gradebook

    root = tmp_path / "course"
    root.mkdir()
    env = course_environment(root)
    write_course_config(root, "kinematics-workbook", timeout=300)
    source = root / "source" / "workbook"
    shutil.copytree(REPO / "notebooks" / "source", source)
    run_nbgrader(["generate_assignment", "workbook"], root, env)
    shutil.copytree(source, root / "submitted" / "teacher" / "workbook")
    shutil.copytree(root / "release" / "workbook", root / "submitted" / "blank" / "workbook")
    run_nbgrader(["autograde", "workbook"], root, env)
    with Gradebook("sqlite:///" + str(root / "gradebook.db"), course_id="kinematics-workbook") as book:
        scores = {}
        for student in ("teacher", "blank"):
            grades = [g for nb in book.find_submission("workbook", student).notebooks for g in nb.grades
                      if g.name.startswith("tests-")]
            scores[student] = {g.name[len("tests-"):]: g.auto_score for g in grades}
    assert scores["teacher"] == {name: float(points) for name, points in POINTS.items()}
    assert scores["blank"] == {name: 0.0 for name in POINTS}
    for student in ("teacher", "blank"):
        for path in (root / "autograded" / student / "workbook").glob("*.ipynb"):
            notebook = nbformat.read(path, as_version=4)
            for cell in notebook.cells:
                if cell.metadata.get("nbgrader", {}).get("grade_id", "").startswith("tests-"):
                    assert not any(o.output_type == "error" for o in cell.outputs), (student, path.name)


def test_every_question_reaches_students_with_its_text_and_an_answer_cell(bundle):
    asked = sum(path.read_text().count("\n%% question ") for path in (REPO / "notebooks" / "text").glob("0*.txt"))
    found = 0
    for path in sorted((bundle / "notebooks").rglob("*.ipynb")):
        cells = nbformat.read(path, as_version=4).cells
        ids = [c.metadata.get("nbgrader", {}).get("grade_id", "") for c in cells]
        for k, grade_id in enumerate(ids):
            if not grade_id.endswith("-question"):
                continue
            found += 1
            question, answer = cells[k], cells[k + 1]
            assert question.cell_type == "markdown" and "?" in question.source, (path.name, grade_id)
            assert question.metadata["nbgrader"]["locked"] and not question.metadata["nbgrader"]["solution"]
            assert ids[k + 1] == grade_id[:-len("-question")]
            assert answer.metadata["nbgrader"]["grade"] and answer.metadata["nbgrader"]["solution"]
            assert answer.source.strip() == "YOUR ANSWER HERE"
    assert found == asked >= 5


def test_the_set_up_cell_runs_where_only_the_release_is_installed(bundle):
    """01's first cell prints versions: it must not ask for a distribution the release does
    not install (it asked for this repo's "kinematics-workbook", which students never have)."""
    dependencies = tomllib.loads((bundle / "pyproject.toml").read_text())["project"]["dependencies"]
    installed = sorted({d.split(">")[0].split("<")[0].split("=")[0].strip().lower() for d in dependencies})
    cell = next(c for c in nbformat.read(bundle / "notebooks" / "01-welcome.ipynb", as_version=4).cells
                if c.cell_type == "code" and "version" in c.source)
    only_the_release = (
        "import importlib.metadata as metadata\n"
        f"installed, real = {installed!r}, metadata.version\n"
        "def version(name):\n"
        "    if name.lower() not in installed:\n"
        "        raise metadata.PackageNotFoundError(name)\n"
        "    return real(name)\n"
        "metadata.version = version\n")
    done = subprocess.run([sys.executable, "-c", only_the_release + cell.source], capture_output=True,
                          text=True, timeout=120, cwd=bundle / "notebooks",
                          env={**os.environ, "PYTHONPATH": str(bundle)})
    assert done.returncode == 0, done.stderr[-2000:]
    assert "numpy" in done.stdout and str(bundle / "kinlib") in done.stdout


def test_the_behaviour_scan_finds_an_answer_whatever_its_name(bundle, tmp_path):
    from autograder.grader.release import find_answers_by_behaviour
    assert find_answers_by_behaviour(bundle) == []
    copy = shutil.copytree(bundle, tmp_path / "copy", ignore=shutil.ignore_patterns("data", "notebooks"))
    shutil.copytree(bundle / "data", copy / "data")
    (copy / "kinlib" / "handy.py").write_text(   # copy_skeleton_at, under another name
        "def pose_bones(bones, angles):\n"
        "    import numpy as np\n"
        "    angles = np.asarray(angles, dtype=float).reshape(-1)\n"
        "    if angles.size != 3 * len(bones):\n"
        "        raise ValueError('3 angles per bone')\n"
        "    posed = [bone.copy() for bone in bones]\n"
        "    for i, bone in enumerate(posed):\n"
        "        bone.xzx = angles[3 * i:3 * i + 3].copy()\n"
        "    return posed\n")
    assert find_answers_by_behaviour(copy) == [
        "kinlib.handy.pose_bones passes every visible case of copy_skeleton_at"]
