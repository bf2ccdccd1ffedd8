"""Gradescope's autograder.zip: what it holds, and run_autograder on a fake /autograder.

The zip is unpacked as Gradescope does (source/, submission/, results/);
run_autograder runs with GRADESCOPE_ROOT pointing there and PYTHON set to
this venv's python. setup.sh's syntax is checked here; it runs for real, with
run_autograder after it, in a clean Debian root in test_gradescope_clean_root.py.
"""
import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from autograder.grader.cases import POINTS
from autograder.grader.gradescope import build
from kinlib.assignment import FUNCTION_NAMES

REPO = Path(__file__).resolve().parents[1]
REFERENCE = REPO / "autograder" / "reference"
HEADER = ("import numpy as np\n"
          "from kinlib.assignment.kinematics_jacobian import H\n"
          "from kinlib.assignment.line_search import MAX_HALVINGS\n")


def reference_py() -> str:
    """The ten reference functions as one student-style .py (calling each other by name)."""
    parts = [HEADER]
    for name in FUNCTION_NAMES:
        lines = (REFERENCE / f"{name}.py").read_text(encoding="utf-8").splitlines()
        parts.append("\n".join(line for line in lines if not line.startswith(
            ("from .", "@specified_by", "from kinlib.assignment import"))))
    return "\n\n".join(parts) + "\n"


@pytest.fixture(scope="module")
def zip_path(gradescope_zip):
    return gradescope_zip


def test_by_default_the_zip_grades_the_cases_the_cli_grades_here(tmp_path):
    from autograder.grader.cases import common
    done = subprocess.run([sys.executable, "-m", "autograder.grader.gradescope.build", "--out", str(tmp_path)],
                          cwd=REPO, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    with zipfile.ZipFile(tmp_path / "autograder.zip") as archive:
        bundled = sorted(Path(n).name for n in archive.namelist() if n.startswith("course-data/"))
    expected = sorted(p.name for p in common.COURSE_DATA.iterdir()) if common.COURSE_DATA.is_dir() else []
    assert bundled == expected


def test_zip_holds_the_scripts_and_the_source_only(zip_path):
    with zipfile.ZipFile(zip_path) as archive:
        infos = archive.infolist()
    names = [info.filename for info in infos]
    assert names == sorted(names)
    modes = {info.filename: (info.external_attr >> 16) & 0o777 for info in infos}
    assert modes["setup.sh"] == 0o755 and modes["run_autograder"] == 0o755
    assert {mode for name, mode in modes.items() if name not in build.SCRIPTS} == {0o644}
    assert all(info.date_time == build.TIMESTAMP for info in infos)
    for needed in ("pyproject.toml", "README.md", "kinlib/__init__.py", "kinlib/assignment/line_search.py",
                   "autograder/__main__.py", "autograder/grader/grade.py", "autograder/grader/sandbox/child.py",
                   "autograder/reference/forward_kinematics.py", "data/hand.json", "data/hand.ply"):
        assert needed in names, needed
    tops = {name.split("/")[0] for name in names}
    assert tops == {"setup.sh", "run_autograder", "pyproject.toml", "README.md", "requirements.txt",
                    "kinlib", "autograder", "data"}
    assert not [n for n in names if "__pycache__" in n or n.endswith(".pyc") or "/." in n
                or n.startswith((".", "tests/", ".venv/", "notebooks/", "course-data/"))]


def test_requirements_are_pyprojects_less_the_jupyter_servers(zip_path):
    import tomllib
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    with zipfile.ZipFile(zip_path) as archive:
        lines = archive.read("requirements.txt").decode().splitlines()
    servers = [spec for spec in project["dependencies"] if spec.startswith(("jupyterlab", "voila", "nbgrader"))]
    assert len(servers) == 3
    assert lines == [spec for spec in project["dependencies"] if spec not in servers] + \
        [spec for spec in project["optional-dependencies"]["test"] if spec.startswith("nbformat")]


def test_zip_is_reproducible(zip_path, tmp_path):
    again = build.build(tmp_path)
    assert again.read_bytes() == zip_path.read_bytes()


def test_setup_sh_parses():
    for script in build.SCRIPTS:
        done = subprocess.run(["bash", "-n", str(build.HERE / script)], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr


def _gradescope_root(zip_path, root: Path) -> Path:
    """A fake /autograder: the zip unpacked in source/, run_autograder copied to the root."""
    source = root / "source"
    with zipfile.ZipFile(zip_path) as archive:
        archive.extractall(source)
        for info in archive.infolist():   # extractall drops the modes
            os.chmod(source / info.filename, (info.external_attr >> 16) & 0o777)
    shutil.copy2(source / "run_autograder", root / "run_autograder")
    (root / "submission").mkdir()
    (root / "results").mkdir()
    return root


def _run_autograder(root: Path) -> dict:
    env = dict(os.environ, GRADESCOPE_ROOT=str(root), PYTHON=sys.executable)
    env.pop("PYTHONPATH", None)
    env.pop("KINLIB_COURSE_DATA", None)
    done = subprocess.run([str(root / "run_autograder")], env=env, capture_output=True,
                          text=True, timeout=300, cwd=root)
    assert done.returncode == 0, f"{done.stdout}\n{done.stderr}"
    return json.loads((root / "results" / "results.json").read_text())


@pytest.fixture(scope="module")
def unpacked(zip_path, tmp_path_factory):
    return _gradescope_root(zip_path, tmp_path_factory.mktemp("autograder"))


def test_the_zip_code_is_what_runs(unpacked):
    env = dict(os.environ, PYTHONPATH=str(unpacked / "source"))
    done = subprocess.run([sys.executable, "-c", "import autograder, kinlib; "
                           "print(autograder.__file__); print(kinlib.__file__)"],
                          cwd=unpacked / "source", env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert all(line.startswith(str(unpacked / "source")) for line in done.stdout.split())


def _check_format(results: dict):
    assert set(results) >= {"score", "max_score", "tests", "output"}
    assert results["tests"]
    for test in results["tests"]:
        assert set(test) >= {"name", "score", "max_score", "output", "visibility"}
        assert test["visibility"] in ("visible", "hidden", "after_due_date", "after_published")
        assert 0 <= test["score"] <= test["max_score"]
    by_function = {}
    for test in results["tests"]:
        name = test["name"].split("/")[0]
        by_function[name] = by_function.get(name, 0) + test["max_score"]
    # each test's points are rounded to 6 decimals; the top-level score is not
    assert by_function == {name: pytest.approx(points, abs=1e-4) for name, points in POINTS.items()}


def test_a_correct_submission_scores_100(unpacked):
    submission = unpacked / "submission"
    (submission / "kinematics.py").write_text(reference_py(), encoding="utf-8")
    results = _run_autograder(unpacked)
    _check_format(results)
    assert results["score"] == 100 and results["max_score"] == 100, \
        [t["name"] for t in results["tests"] if t["score"] < t["max_score"]]


def test_a_buggy_submission_scores_less(unpacked):
    for old in (unpacked / "submission").iterdir():
        old.unlink()
    text = reference_py()
    buggy = text.replace("if f(proj_z(z + sigma * dz)) < energy:", "if f(proj_z(z + sigma * dz)) <= energy:")
    assert buggy != text
    # a notebook and a .py in a folder: graded together, the later definition winning
    import nbformat
    notebook = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(text)])
    nbformat.write(notebook, unpacked / "submission" / "part1.ipynb")
    (unpacked / "submission" / "zz").mkdir()
    (unpacked / "submission" / "zz" / "fix.py").write_text(
        "import numpy as np\nfrom kinlib.assignment.line_search import MAX_HALVINGS\n\n"
        + buggy[buggy.index("def line_search"):buggy.index("def projected_gradient_descent")])
    results = _run_autograder(unpacked)
    _check_format(results)
    assert results["max_score"] == 100 and 100 - POINTS["line_search"] < results["score"] < 100
    failed = {t["name"].split("/")[0] for t in results["tests"] if t["score"] < t["max_score"]}
    assert failed == {"line_search"}


def test_no_submission_files_still_gives_a_results_json(unpacked):
    for old in sorted((unpacked / "submission").rglob("*"), reverse=True):
        old.rmdir() if old.is_dir() else old.unlink()
    (unpacked / "submission" / "notes.txt").write_text("I did not finish")
    results = _run_autograder(unpacked)
    assert results["score"] == 0 and "No .py or .ipynb" in results["output"]
