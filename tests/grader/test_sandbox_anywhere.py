"""The sandbox grades from wherever the project and its Python sit (issue 23).

Each test grades the reference's euler_angles_to_transform (8 points) in a
fresh grader process started from a copy of the checkout or a venv in an
awkward place, and checks that the points came back from bubblewrap: a
checkout under /tmp (pytest's tmp_path: every folder above it mode 0700) in
a folder with spaces, a venv under /tmp on the system Python, a venv on a
pyenv Python inside a home folder of mode 0750, and the grader run by an
ordinary user (bubblewrap's unprivileged user namespace) rather than root
(the child's own uid). They need bubblewrap (skip without it, fail in CI).

The venvs: one per session fixture, built with only what grading one
function imports (numpy, nbformat), at the versions the lock gives the venv's
Python (requirements/test.txt as constraints: numpy differs between 3.11 and 3.12+).
"""
from __future__ import annotations

import json
import os
import secrets
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

import autograder.grader.runner as runner
from conftest import REPO, require
from reference_submission import write_reference_submission

FUNCTION, POINTS = "euler_angles_to_transform", 8.0
SYSTEM_PYTHON = Path("/usr/bin/python3.11")
PYENV_VERSIONS = Path("/root/.pyenv/versions")
GRADE_ONE = '''
import json, sys
import autograder
from autograder.grader.grade import grade_submission
report = grade_submission(sys.argv[1], functions=[sys.argv[2]])
print("REPORT " + json.dumps({"by_function": report.by_function(), "sandbox": report.sandbox,
                              "problems": report.problems, "grader": autograder.__file__}))
'''


def _require_bubblewrap():
    require(runner.bubblewrap_works(), "bubblewrap (bwrap) is not installed or does not work here")


@pytest.fixture(autouse=True)
def needs_bubblewrap(monkeypatch):
    _require_bubblewrap()
    monkeypatch.delenv("KIN_SANDBOX", raising=False)


def _copy_checkout(folder: Path) -> Path:
    """kinlib/, autograder/ and data/ copied into ``folder`` (a real copy: the
    grader finds kinlib beside itself, symlinks resolved)."""
    folder.mkdir(parents=True, exist_ok=True)
    for name in ("kinlib", "autograder", "data"):
        shutil.copytree(REPO / name, folder / name,
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    return folder


def _venv(python: Path, target: Path) -> Path:
    """A venv at ``target`` on ``python`` with the lock's numpy and nbformat; its python."""
    pins = [line.rstrip(" \\") for line in (REPO / "requirements" / "test.txt").read_text().splitlines()
            if line and line[0] not in " #\t-"]
    subprocess.run([str(python), "-m", "venv", str(target)], check=True, timeout=300)
    constraints = target / "lock-constraints.txt"
    constraints.write_text("\n".join(pins) + "\n")
    subprocess.run([str(target / "bin" / "python"), "-m", "pip", "install", "-q", "-c", str(constraints),
                    "numpy", "nbformat"], check=True, timeout=600, capture_output=True)
    return target / "bin" / "python"


def _pyenv_python() -> Path | None:
    found = sorted(PYENV_VERSIONS.glob("3.11*/bin/python3.11"))
    return found[-1] if found else None


@pytest.fixture(scope="session")
def open_place():
    """A folder under /tmp every user may enter (mode 0755, its name with a space),
    holding a copy of the checkout, a submission and a venv on the system Python."""
    _require_bubblewrap()
    require(SYSTEM_PYTHON.is_file(), f"{SYSTEM_PYTHON} is not installed")
    folder = Path(tempfile.mkdtemp(prefix="kin open place ", dir="/tmp"))
    try:
        os.chmod(folder, 0o755)
        checkout = _copy_checkout(folder / "check out")
        python = _venv(SYSTEM_PYTHON, folder / "system venv")
        submission = write_reference_submission(folder / "reference submission.py")
        yield checkout, python, submission
    finally:
        shutil.rmtree(folder, ignore_errors=True)


@pytest.fixture(scope="session")
def closed_home(tmp_path_factory):
    """A home folder of mode 0750 holding a copy of the checkout and a venv on a pyenv Python."""
    _require_bubblewrap()
    pyenv = _pyenv_python()
    require(pyenv is not None, f"no pyenv Python 3.11 in {PYENV_VERSIONS}")
    home = tmp_path_factory.mktemp("homes") / "kin ta"
    home.mkdir(mode=0o750)
    os.chmod(home, 0o750)
    checkout = _copy_checkout(home / "course" / "check out")
    python = _venv(pyenv, home / ".venvs" / "kin")
    return checkout, python


def grade_from(python, checkout: Path, submission: Path, user: str | None = None) -> dict:
    """Grade FUNCTION of ``submission`` in a new grader process: ``python`` run from
    ``checkout`` (as ``user`` when given), with a bare environment; its report."""
    command = [str(python), "-c", GRADE_ONE, str(submission), FUNCTION]
    if user is not None:
        command = [shutil.which("runuser"), "-u", user, "--", *command]
    env = {"PATH": "/usr/bin:/bin", "HOME": "/tmp", "LANG": "C.UTF-8", "PYTHONPATH": str(checkout)}
    done = subprocess.run(command, cwd=checkout, env=env, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    report = json.loads(done.stdout.split("REPORT ", 1)[1])
    assert Path(report["grader"]).is_relative_to(checkout), report["grader"]   # the copy, not REPO
    return report


def assert_graded_in_bubblewrap(report: dict, who: str):
    assert report["problems"] == {}
    assert report["by_function"][FUNCTION] == [POINTS, POINTS]
    assert report["sandbox"].startswith("submissions run in bubblewrap"), report["sandbox"]
    assert who in report["sandbox"], report["sandbox"]


ROOTS_CHILD = "as a uid of their own (not root)"


def test_a_checkout_under_tmp_in_a_folder_with_spaces_grades_in_bubblewrap(tmp_path):
    checkout = _copy_checkout(tmp_path / "my course" / "kin check out")
    submission = write_reference_submission(tmp_path / "my course" / "a submission.py")
    report = grade_from(sys.executable, checkout, submission)
    assert_graded_in_bubblewrap(report, ROOTS_CHILD if os.geteuid() == 0 else "user namespace")


def test_a_venv_under_tmp_on_the_system_python_grades_in_bubblewrap(open_place):
    checkout, python, submission = open_place
    assert str(python).startswith("/tmp/")
    report = grade_from(python, checkout, submission)
    assert_graded_in_bubblewrap(report, ROOTS_CHILD if os.geteuid() == 0 else "user namespace")


def test_a_pyenv_venv_in_a_home_folder_of_mode_0750_grades_in_bubblewrap(closed_home, tmp_path):
    checkout, python = closed_home
    submission = write_reference_submission(tmp_path / "submission.py")
    report = grade_from(python, checkout, submission)
    assert_graded_in_bubblewrap(report, ROOTS_CHILD if os.geteuid() == 0 else "user namespace")


@pytest.fixture
def ordinary_user():
    """A throwaway user with no home, removed after the test (needs root and useradd)."""
    require(os.geteuid() == 0, "making a throwaway user needs root")
    require(shutil.which("useradd") and shutil.which("runuser"), "useradd or runuser missing")
    name = f"kin-sbx-{secrets.token_hex(3)}"
    subprocess.run(["useradd", "--no-create-home", "--home-dir", "/nonexistent",
                    "--shell", "/usr/sbin/nologin", name], check=True, timeout=60)
    try:
        yield name
    finally:
        subprocess.run(["userdel", name], timeout=60)


def test_an_ordinary_user_grades_in_bubblewraps_user_namespace(open_place, ordinary_user):
    checkout, python, submission = open_place
    report = grade_from(python, checkout, submission, user=ordinary_user)
    assert_graded_in_bubblewrap(report, "as this user in a user namespace")
