"""make course: an nbgrader course folder in one command (the robot uses it for real)."""
import os
import shlex
import stat
import subprocess
import sys

import pytest

from autograder.distribute.course import autograde_timeout, make_student_python, open_python, student_packages
from conftest import REPO


def test_course_init_makes_a_course_nbgrader_can_run_from(tmp_path):
    root = tmp_path / "course"
    done = subprocess.run([sys.executable, "-m", "autograder", "course", "init", str(root)], cwd=REPO,
                          capture_output=True, text=True, timeout=900,
                          env={**os.environ, "STUDENT_PYTHON": ""})
    assert done.returncode == 0, done.stderr
    config = (root / "nbgrader_config.py").read_text()
    timeout = int(config.split("c.Execute.timeout = ")[1].split()[0])
    assert timeout >= 120 and timeout % 60 == 0
    for assignment, notebooks in (("workbook", 7), ("bonus", 1)):
        assert len(list((root / "release" / assignment).glob("*.ipynb"))) == notebooks
    assert stat.S_IMODE((root / "exchange").stat().st_mode) & 0o777 == 0o777
    readme = (root / "README.md").read_text()
    for step in ("release_assignment workbook", "collect workbook", "autograde workbook",
                 "generate_feedback workbook", "nbgrader export", "--by-student submitted"):
        assert step in readme
    # No --student-python: the README and the output give the one command that makes one.
    assert "course student-python /opt/kinematics-workbook/python" in readme
    assert "make one with:" in done.stdout and "course student-python" in done.stdout
    again = subprocess.run([sys.executable, "-m", "autograder", "course", "init", str(root)], cwd=REPO,
                           capture_output=True, text=True, timeout=300)
    assert again.returncode == 2 and "already a course" in again.stderr


def test_the_timeout_covers_the_slowest_functions_budgets_five_times():
    from autograder.grader.budgets import budgets_for
    from autograder.grader.cases import DEFAULT_SEED
    from kinlib.assignment import ALL_FUNCTION_NAMES
    totals = {}
    for case_id, budget in budgets_for(ALL_FUNCTION_NAMES, DEFAULT_SEED).items():
        totals[case_id.split("/")[0]] = totals.get(case_id.split("/")[0], 0) + budget.seconds
    assert autograde_timeout() >= 5 * max(totals.values()) + 120


def test_a_python_under_a_folder_closed_to_others_is_refused_naming_the_folder(tmp_path):
    closed = tmp_path / "closed"
    (closed / "bin").mkdir(parents=True)
    python = closed / "bin" / "python3"
    python.write_text(f"#!/bin/sh\nexec {shlex.quote(sys.executable)} \"$@\"\n")   # a checkout path may hold spaces
    python.chmod(0o755)
    closed.chmod(0o700)
    with pytest.raises(RuntimeError, match="no Python that every student account can run") as raised:
        open_python(python)
    assert f"{python}: under " in str(raised.value) and str(closed) in str(raised.value)
    assert "--base-python" in str(raised.value)


def test_a_missing_base_python_is_refused_naming_it(tmp_path):
    with pytest.raises(RuntimeError, match=f"{tmp_path / 'nowhere'}: not found"):
        open_python(tmp_path / "nowhere")


def test_the_student_python_goes_only_into_an_empty_folder_or_an_earlier_venv(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(RuntimeError, match=f"--student-python {tmp_path}: the folder exists and is not a venv"):
        make_student_python(tmp_path)
    assert (tmp_path / "notes.txt").read_text() == "mine"


def test_the_students_get_nbgrader_and_the_release_packages_but_not_the_graders():
    packages = student_packages()
    assert {"nbgrader", "numpy", "jupyterlab", "pythreejs", "setuptools"} <= set(packages)
    assert not set(packages) & {"casadi", "voila"}   # the lab's and the lecturer's, not the students'


def test_the_students_python_gets_the_very_versions_the_tests_run_with():
    from importlib import metadata

    for name in ("nbgrader", "numpy", "jupyterlab", "pythreejs", "ipywidgets"):
        assert student_packages()[name] == metadata.version(name), name


def test_a_bad_base_python_stops_course_init_before_it_makes_anything(tmp_path):
    root = tmp_path / "course"
    done = subprocess.run([sys.executable, "-m", "autograder", "course", "init", str(root),
                           "--student-python", str(tmp_path / "python"),
                           "--base-python", str(tmp_path / "nowhere")],
                          cwd=REPO, capture_output=True, text=True, timeout=300,
                          env={**os.environ, "STUDENT_PYTHON": ""})
    assert done.returncode == 2 and f"{tmp_path / 'nowhere'}: not found" in done.stderr
    assert not root.exists() and not (tmp_path / "python").exists()


def test_the_course_readme_names_the_workbooks_exporter_and_its_columns(tmp_path):
    from autograder.distribute.course import term_readme
    from autograder.grader.nbgrader_export import HEADER
    readme = term_readme(tmp_path, "kinematics-workbook", 600, tmp_path / "exchange")
    step = readme.split("\n7. Export:")[1].split("\n\n")[0]
    assert "nbgrader export --exporter=autograder.grader.nbgrader_export.WorkbookExport" in step
    for column in ("automatic_score", "automatic_max_score", "written_score", "written_max_score",
                   "written_to_grade", "late_submission_penalty"):
        assert f"`{column}`" in step and column in HEADER, column
