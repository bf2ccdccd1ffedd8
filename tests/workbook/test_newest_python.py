"""The project on the newest Python this machine has, as a user with that Python gets it.

Students and TAs come with Python 3.12, 3.13 and newer. This test builds a
venv with the newest CPython found here (PATH and pyenv's versions), under
pytest's tmp_path (so under /tmp, as from a fresh clone there), installs it
exactly as the Makefile does (the lock with hashes, then the project), and
grades the reference written as a student submission with the CLI, in the
sandbox: the whole 100. It costs about a minute (the install) plus one grade.
"""
import json
import os
import re
import subprocess
from pathlib import Path

import pytest

from conftest import IN_CI, REPO, require
from reference_submission import write_reference_submission


def _version(python: str) -> tuple[int, int] | None:
    try:
        out = subprocess.run([python, "-c", "import sys; print(*sys.version_info[:2])"],
                             capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return None
    if out.returncode != 0:
        return None
    major, minor = map(int, out.stdout.split())
    return major, minor


def newest_python() -> tuple[str, tuple[int, int]] | None:
    """The newest CPython >= 3.12 on PATH or among pyenv's versions, or None."""
    candidates = set()
    for folder in os.environ.get("PATH", "").split(os.pathsep):
        for path in Path(folder).glob("python3.*") if Path(folder).is_dir() else ():
            if re.fullmatch(r"python3\.\d+", path.name):
                candidates.add(str(path))
    pyenv = Path(os.environ.get("PYENV_ROOT", Path.home() / ".pyenv")) / "versions"
    for path in pyenv.glob("3.*/bin/python3"):
        candidates.add(str(path))
    found = [(v, p) for p in candidates if (v := _version(p)) and v >= (3, 12)]
    if not found:
        return None
    version, path = max(found)
    return path, version


@pytest.fixture(scope="module")
def newest_venv(tmp_path_factory) -> Path:
    found = newest_python()
    require(found is not None, "no Python 3.12 or newer on PATH or in pyenv")
    python, version = found
    venv = tmp_path_factory.mktemp("newest python") / f"venv {version[0]}.{version[1]}"
    subprocess.run([python, "-m", "venv", str(venv)], check=True, timeout=300)
    pip = [str(venv / "bin" / "python"), "-m", "pip", "install", "--quiet"]
    subprocess.run([*pip, "--require-hashes", "--no-deps", "-r", str(REPO / "requirements" / "test.txt")],
                   check=True, timeout=1800)
    subprocess.run([*pip, "--no-deps", "--no-build-isolation", "-e", str(REPO)], check=True, timeout=600)
    check = subprocess.run([str(venv / "bin" / "python"), "-m", "pip", "check"],
                           capture_output=True, text=True, timeout=300)
    assert check.returncode == 0, check.stdout + check.stderr
    return venv


def test_the_lock_installs_on_the_newest_python_and_grades_the_reference_100(newest_venv, tmp_path):
    python = newest_venv / "bin" / "python"
    version = subprocess.run([str(python), "-c", "import sys; print(sys.version_info[:2])"],
                             capture_output=True, text=True, check=True).stdout
    assert version.strip() != "(3, 11)"
    submission = write_reference_submission(tmp_path / "reference.py")
    out = tmp_path / "grades"
    run = subprocess.run([str(python), "-m", "autograder", "grade", str(submission), "--out", str(out),
                          "--quiet"], capture_output=True, text=True, timeout=1800,
                         env={**os.environ, "PYTHONPATH": ""})
    assert run.returncode == 0, f"exit {run.returncode}\n{run.stdout[-3000:]}\n{run.stderr[-3000:]}"
    results = json.loads((out / "reference" / "results.json").read_text())
    assert results["score"] == results["max_score"] == 100, results["score"]
    if IN_CI:   # CI installs bubblewrap: the grade must come back from inside it
        assert "submissions run in bubblewrap" in results["output"], results["output"]
        assert "a seccomp filter (no new namespaces" in results["output"], results["output"]
