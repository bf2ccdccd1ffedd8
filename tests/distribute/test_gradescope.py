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
from autograder.distribute.gradescope import build, check
from kinlib.assignment import FUNCTION_NAMES

REPO = Path(__file__).resolve().parents[2]
REFERENCE = REPO / "autograder" / "reference"
HEADER = ("import numpy as np\n"
          "from kinlib.assignment.kinematics_jacobian import H\n"
          "from kinlib.assignment.line_search import MAX_HALVINGS\n")


def reference_py() -> str:
    """The reference functions as one student-style .py (calling each other by name)."""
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
    done = subprocess.run([sys.executable, "-m", "autograder.distribute.gradescope.build", "--out", str(tmp_path)],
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


def test_the_zip_installs_the_lock_of_pyprojects_dependencies_less_the_jupyter_servers(zip_path):
    import tomllib
    pyproject = tomllib.loads((REPO / "pyproject.toml").read_text())
    project = pyproject["project"]
    servers = [spec for spec in project["dependencies"] if spec.startswith(("jupyterlab", "voila", "nbgrader"))]
    assert len(servers) == 3
    rule = [spec for spec in project["dependencies"] if spec not in servers] + \
        [spec for spec in project["optional-dependencies"]["test"] if spec.startswith("nbformat")]
    assert build.requirements() == rule
    assert pyproject["dependency-groups"]["gradescope"] == rule   # what uv.lock resolves for the zip
    with zipfile.ZipFile(zip_path) as archive:
        shipped = archive.read("requirements.txt")
    # the export of that group (tests/workbook/test_lock.py: every pin locked, with hashes)
    assert shipped == (REPO / "autograder" / "distribute" / "gradescope" / "requirements.txt").read_bytes()
    assert b"--hash=sha256:" in shipped


def test_zip_is_reproducible(zip_path, tmp_path):
    again = build.build(tmp_path)
    assert again.read_bytes() == zip_path.read_bytes()


def test_setup_sh_parses():
    for script in build.SCRIPTS:
        done = subprocess.run(["bash", "-n", str(build.HERE / script)], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr


def _run_autograder(root: Path) -> dict:
    done = check.run_autograder(root, timeout=300)
    assert done.returncode == 0, f"{done.stdout}\n{done.stderr}"
    return json.loads((root / "results" / "results.json").read_text())


@pytest.fixture(scope="module")
def unpacked(zip_path, tmp_path_factory):
    return check.unpack(zip_path, tmp_path_factory.mktemp("autograder"))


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


def test_gradescope_check_runs_the_zip_on_a_submission_here(zip_path, tmp_path, capfd):
    # what `make gradescope-check SUBMISSION=...` runs: the same results.json as Gradescope's
    (tmp_path / "upload").mkdir()
    (tmp_path / "upload" / "kinematics.py").write_text(reference_py(), encoding="utf-8")
    results = tmp_path / "results.json"
    status = check.main([str(tmp_path / "upload"), "--zip", str(zip_path), "--results", str(results)])
    printed = capfd.readouterr().out
    assert status == 0, printed
    assert json.loads(results.read_text())["score"] == 100
    assert "grading 1 file(s): kinematics.py" in printed
    assert printed.rstrip().endswith("score 100 / 100")


def test_gradescope_check_names_a_missing_submission(zip_path, tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        check.main([str(tmp_path / "nowhere.ipynb"), "--zip", str(zip_path)])
    assert stop.value.code == 2
    assert "PATH: no such file or folder" in capsys.readouterr().err


def test_run_autograder_help_prints_its_use_and_grades_nothing(unpacked):
    (unpacked / "results" / "results.json").unlink(missing_ok=True)
    env = dict(os.environ, GRADESCOPE_ROOT=str(unpacked), PYTHON=sys.executable)
    for argument in ("--help", "-h"):
        done = subprocess.run([str(unpacked / "run_autograder"), argument], env=env,
                              capture_output=True, text=True, timeout=60)
        assert done.returncode == 0, done.stderr
        assert "Gradescope runs this for every submission" in done.stdout
        assert "make gradescope-check" in done.stdout
        assert not (unpacked / "results" / "results.json").exists()
    done = subprocess.run([str(unpacked / "run_autograder"), "--grade-fast"], env=env,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "usage: run_autograder" in done.stderr
    assert not (unpacked / "results" / "results.json").exists()


def test_a_grader_failure_records_no_score(unpacked, tmp_path):
    # the CLI exits 4 (the grader failed): no results.json, so Gradescope records
    # no score instead of a 0 the student did not earn
    (unpacked / "results" / "results.json").write_text('{"score": 100}')   # an earlier run's
    (unpacked / "submission" / "kinematics.py").write_text(reference_py(), encoding="utf-8")
    failing = tmp_path / "python"
    failing.write_text(f'#!/bin/sh\n[ "$1 $2 $3" = "-m autograder grade" ] && '
                       f'{{ echo "grader broke" >&2; exit 4; }}\nexec {sys.executable!s} "$@"\n')
    failing.chmod(0o755)
    try:
        done = check.run_autograder(unpacked, python=str(failing), timeout=120)
        assert done.returncode == 1, done.stdout + done.stderr
        assert "NOT GRADED: the autograder failed (python -m autograder exited with 4)" in done.stdout
        assert not (unpacked / "results" / "results.json").exists()
    finally:
        (unpacked / "submission" / "kinematics.py").unlink()


def test_setup_plan_changes_nothing(tmp_path):
    # apt stand-ins that log their arguments: --plan may read package lists, but
    # only into a temporary folder of its own, and installs nothing
    stubs, source = tmp_path / "bin", tmp_path / "source"
    stubs.mkdir()
    log = tmp_path / "apt.log"
    for tool in ("apt-get", "apt-cache"):
        (stubs / tool).write_text(f'#!/bin/sh\necho "{tool} $*" >> {log}\n'
                                  '[ "${*##* }" = bubblewrap ] && echo "  Candidate: 0.8.0-2"\nexit 0\n')
        (stubs / tool).chmod(0o755)
    source.mkdir()
    shutil.copy2(REPO / "autograder" / "distribute" / "gradescope" / "setup.sh", source / "setup.sh")
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    env = dict(os.environ, PATH=f"{stubs}:{os.environ['PATH']}", TMPDIR=str(scratch))
    done = subprocess.run(["bash", str(source / "setup.sh"), "--plan"], env=env,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    calls = log.read_text().splitlines()
    assert [c for c in calls if c.startswith("apt-get")] == \
        [next(c for c in calls if c.startswith("apt-get"))]   # one call: update
    update = calls[0] if calls[0].startswith("apt-get") else next(c for c in calls if c.startswith("apt-get"))
    assert update.endswith(" update -qq") and f"Dir::State::Lists={scratch}/kin-setup-plan." in update
    assert all("Dir::State::Lists=" in c for c in calls)   # apt-cache reads those lists too
    assert "would apt-get install" in done.stdout and "bubblewrap" in done.stdout
    assert sorted(p.name for p in source.iterdir()) == ["setup.sh"]   # no venv
    assert list(scratch.iterdir()) == []                                 # its lists removed
    help_text = subprocess.run(["bash", str(source / "setup.sh"), "--help"], capture_output=True,
                               text=True, timeout=60)
    assert help_text.returncode == 0 and "--plan" in help_text.stdout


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
