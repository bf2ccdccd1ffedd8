"""Every command a TA, lecturer or developer types answers ``--help``, and does nothing else.

Found on a TA's walk: ``python -m autograder course --help`` was refused
("unrecognized arguments"), ``run_autograder --help`` graded an empty
submission and wrote a results.json with score 0, and ``readme_gifs --help``
wrote four GIFs into a folder named ``--help``. Each command here runs with
``--help`` in an empty folder: it exits 0, prints its usage, and leaves the
folder (and its HOME) empty.
"""
import os
import subprocess
import sys

import pytest

from conftest import REPO

MODULES = [
    "autograder", "autograder grade", "autograder summary", "autograder cases",
    "autograder course", "autograder course init", "autograder course student-python",
    "autograder course preflight",
    "autograder.distribute.release", "autograder.grader.golden", "autograder.distribute.visible",
    "autograder.distribute.gradescope.build", "autograder.distribute.gradescope.check",
    "autograder.grader.gradescope.build",   # the old command, kept by a shim (issue 28)
    "autograder.lab.ik_optima", "autograder.lab.readme_gifs", "autograder.lab.lecture.serve",
    "data.generate_rigs",
]
SCRIPTS = ["autograder/distribute/gradescope/setup.sh", "autograder/distribute/gradescope/run_autograder"]


def _help(command: list[str], folder) -> subprocess.CompletedProcess:
    home = folder / "home"
    home.mkdir()
    # the compiled IK's cache is the one thing allowed (the lecture package builds it
    # when imported: autograder/lab/native/library.py), kept apart from the folder
    env = dict(os.environ, HOME=str(home), PYTHONPATH=str(REPO),
               KINLIB_NATIVE_CACHE=str(folder.parent / f"{folder.name}-native-cache"),
               GRADESCOPE_ROOT=str(folder / "autograder"), MPLBACKEND="Agg")
    done = subprocess.run(command + ["--help"], cwd=folder, env=env, capture_output=True,
                          text=True, timeout=120)
    home.rmdir()   # fails if the command wrote anything there
    return done


@pytest.mark.parametrize("module", MODULES)
def test_a_module_answers_help_and_writes_nothing(module, tmp_path):
    done = _help([sys.executable, "-m", *module.split()], tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.startswith("usage: "), done.stdout[:300]
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("script", SCRIPTS)
def test_a_script_answers_help_and_writes_nothing(script, tmp_path):
    done = _help(["bash", str(REPO / script)], tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "usage" in done.stdout.lower() or "Gradescope runs this" in done.stdout
    assert list(tmp_path.iterdir()) == []
