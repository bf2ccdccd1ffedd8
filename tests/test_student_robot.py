"""The path a student really walks, graded by every front end.

From a fresh student release (``build_release``, what ``make release`` makes):

* **alice** fills in every answer cell with an independent correct solution
  (tests/submissions/base_solution.py), adds scratch cells that use demo
  variables and one that raises, runs every notebook in order in a kernel
  (so ``my-answers/`` is written by the notebooks) and saves them with
  their outputs and ``.ipynb_checkpoints/``;
* **bob** is alice with one bug put into his ``forward_kinematics`` answer
  cell, notebook 03 run again;
* **blank** hands in the release untouched.

Each is graded three ways — the CLI, a real nbgrader course (generate,
release, fetch, submit, collect, autograde; the exchange in a temp folder)
and Gradescope's ``run_autograder`` on a fake ``/autograder`` — and the
scores must agree function by function: alice 100 everywhere, bob loses
points on forward_kinematics only, blank 0 with one "not written yet" line
per function.
"""
import csv
import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import nbformat
import pytest

import student_robot
from autograder.grader.cases import POINTS
from autograder.grader.course import init_course
from autograder.grader.nbgrader_course import course_environment, run_nbgrader
from autograder.grader.release import ASSIGNMENT, build_release
from conftest import REPO, require

COURSE = "kinematics-workbook"
FK_BUG = ("T[i] = parent_T @ local", "T[i] = local @ parent_T")   # product order swapped
STUDENTS = ("alice", "bob", "blank")


@pytest.fixture(scope="module")
def course_data():
    from autograder.grader.cases import common
    # All three front ends must run the same cases: with the course rigs (the
    # Gradescope zip is built with them below).
    require(common.COURSE_DATA.is_dir(), f"course rigs not found in {common.COURSE_DATA}")
    return common.COURSE_DATA


@pytest.fixture(scope="module")
def students(tmp_path_factory, course_data):
    """``{student: their bundle}`` after they worked through it."""
    root = tmp_path_factory.mktemp("students")
    release = build_release(root / "release")
    bundles = {}
    alice = shutil.copytree(release, root / "alice")
    errors = student_robot.work_through(alice, student_robot.correct_answers())
    # Only the scratch cell that raises on purpose raised.
    assert {name: [source for source, _ in failed] for name, failed in errors.items() if failed} == {
        "07-ik-solver": [student_robot.ERROR_CELL]}, errors
    bundles["alice"] = alice

    bob = shutil.copytree(alice, root / "bob")
    notebook_path = bob / "notebooks" / "03-forward-kinematics.ipynb"
    notebook = nbformat.read(notebook_path, as_version=4)
    cell = next(c for c in notebook.cells
                if c.metadata.get("nbgrader", {}).get("grade_id") == "answer-forward_kinematics")
    assert cell.source.count(FK_BUG[0]) == 1
    cell.source = cell.source.replace(*FK_BUG)
    nbformat.write(notebook, notebook_path)
    failed = student_robot.run_in_kernel(notebook_path, bob)
    assert failed and all(source.startswith(("check('forward_kinematics')", "check('transformed_tips')"))
                          for source, _ in failed), failed   # his visible checks tell him
    bundles["bob"] = bob

    bundles["blank"] = shutil.copytree(release, root / "blank")
    return bundles


# ---- the three front ends ---------------------------------------------------------

def _cli(students, out: Path) -> dict:
    """``{student: results.json}`` from ``python -m autograder grade`` on each notebooks/ folder."""
    staged = out.parent / "cli-submissions"
    for student, bundle in students.items():
        shutil.copytree(bundle / "notebooks", staged / student)
    done = subprocess.run([sys.executable, "-m", "autograder", "grade",
                           *(str(staged / s) for s in STUDENTS), "--out", str(out), "--workers", "2"],
                          cwd=REPO, capture_output=True, text=True, timeout=1200)
    assert done.returncode == 0, done.stderr[-3000:]
    return {s: json.loads((out / s / "results.json").read_text()) for s in STUDENTS}


def _gradescope(students, root: Path, course_data: Path) -> dict:
    """``{student: results.json}`` from run_autograder on a fake /autograder per student."""
    build = subprocess.run([sys.executable, "-m", "autograder.grader.gradescope.build", "--out", str(root),
                            "--course-data", str(course_data)], cwd=REPO, capture_output=True,
                           text=True, timeout=300)
    assert build.returncode == 0, build.stderr
    results, running = {}, {}
    for student, bundle in students.items():
        top = root / student
        source = top / "source"
        with zipfile.ZipFile(root / "autograder.zip") as archive:
            archive.extractall(source)
            for info in archive.infolist():   # extractall drops the modes
                os.chmod(source / info.filename, (info.external_attr >> 16) & 0o777)
        # Gradescope unpacks what the student uploads (here the notebooks/ folder) into submission/.
        shutil.copytree(bundle / "notebooks", top / "submission" / "notebooks")
        (top / "results").mkdir()
        env = dict(os.environ, GRADESCOPE_ROOT=str(top), PYTHON=sys.executable)
        for name in ("PYTHONPATH", "KINLIB_COURSE_DATA"):
            env.pop(name, None)
        running[student] = subprocess.Popen([str(source / "run_autograder")], env=env, cwd=top,
                                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    for student, process in running.items():
        output, _ = process.communicate(timeout=1200)
        assert process.returncode == 0, output
        results[student] = json.loads((root / student / "results" / "results.json").read_text())
    return results


def _as_student(root: Path, student: str, arguments: list[str], cwd: Path):
    """An nbgrader command run by ``student``, in their own home. They share this
    machine's one Unix user, so the exchange is told who submits (``student_id``)."""
    env = course_environment(root / "homes" / student)
    return run_nbgrader(arguments + ["--course", COURSE, f"--Exchange.root={root / 'exchange'}",
                                     f"--CourseDirectory.student_id={student}"], cwd, env)


def _nbgrader(students, root: Path) -> dict:
    """``{student: {function: score}}`` from a real nbgrader course."""
    from nbgrader.api import Gradebook

    init_course(root, COURSE)   # what `make course` makes
    env = course_environment(root)
    run_nbgrader(["release_assignment", ASSIGNMENT, "--force"], root, env)
    for student, bundle in students.items():
        run_nbgrader(["db", "student", "add", student], root, env)
        work = root / "homes" / student / "work"
        work.mkdir(parents=True)
        _as_student(root, student, ["fetch_assignment", ASSIGNMENT], work)
        fetched = work / ASSIGNMENT
        assert sorted(p.name for p in fetched.glob("*.ipynb")) == sorted(
            p.name for p in (bundle / "notebooks").glob("*.ipynb"))
        # The student worked in the fetched folder: it holds what they saved.
        for path in (bundle / "notebooks").iterdir():
            if path.name == "bonus":
                continue   # the bonus is nbgrader's second assignment
            target = fetched / path.name
            shutil.rmtree(target, ignore_errors=True) if target.is_dir() else None
            (shutil.copytree if path.is_dir() else shutil.copy)(path, target)
        _as_student(root, student, ["submit", ASSIGNMENT], work)
    run_nbgrader(["collect", ASSIGNMENT], root, env)
    run_nbgrader(["autograde", ASSIGNMENT], root, env, timeout=1800)
    scores = {}
    with Gradebook("sqlite:///" + str(root / "gradebook.db"), course_id=COURSE) as book:
        for student in students:
            grades = [g for notebook in book.find_submission(ASSIGNMENT, student).notebooks
                      for g in notebook.grades if g.name.startswith("tests-")]
            scores[student] = {g.name[len("tests-"):]: g.score for g in grades}
    return scores


@pytest.fixture(scope="module")
def graded(students, tmp_path_factory, course_data):
    root = tmp_path_factory.mktemp("graded")
    cli = _cli(students, root / "cli")
    gradescope = _gradescope(students, root / "gradescope", course_data)
    nbgrader = _nbgrader({s: students[s] for s in ("alice", "bob")}, root / "nbgrader")
    return {"cli": cli, "gradescope": gradescope, "nbgrader": nbgrader, "out": root / "cli"}


def _by_function(results: dict) -> dict:
    return {name: part["score"] for name, part in results["extra_data"]["by_function"].items()}


# ---- what they get ----------------------------------------------------------------

def test_a_correct_release_filled_in_by_hand_scores_100_in_every_front_end(graded):
    full = {name: float(points) for name, points in POINTS.items()}
    assert _by_function(graded["cli"]["alice"]) == full
    assert graded["cli"]["alice"]["score"] == 100
    assert _by_function(graded["gradescope"]["alice"]) == full
    assert graded["gradescope"]["alice"]["score"] == 100
    assert graded["nbgrader"]["alice"] == full


def test_a_bug_in_forward_kinematics_costs_forward_kinematics_only_and_the_same_everywhere(graded):
    cli = _by_function(graded["cli"]["bob"])
    assert 0 <= cli["forward_kinematics"] < POINTS["forward_kinematics"]
    assert {n: s for n, s in cli.items() if n != "forward_kinematics"} == {
        n: float(p) for n, p in POINTS.items() if n != "forward_kinematics"}
    assert _by_function(graded["gradescope"]["bob"]) == cli
    assert graded["nbgrader"]["bob"] == cli


def test_the_untouched_release_scores_0_with_one_line_per_function_saying_it_is_not_written(graded):
    for front_end in ("cli", "gradescope"):
        results = graded[front_end]["blank"]
        assert results["score"] == 0
        lines = results["output"].splitlines()
        for name in POINTS:
            said = [line for line in lines if line.startswith(f"{name}: ")]
            assert len(said) == 1 and "not written yet" in said[0], (front_end, name, said)
        assert "Traceback" not in results["output"]


def test_loading_problems_are_said_once_not_once_per_case(graded):
    for student in STUDENTS:
        results = graded["cli"][student]
        assert "Traceback" not in json.dumps(results["tests"])
        assert all(len(test["output"]) < 2000 for test in results["tests"])


def test_the_batch_csv_lists_each_student_with_their_score(graded):
    with open(graded["out"] / "grades.csv") as file:
        rows = {row["submission"]: row for row in csv.DictReader(file)}
    assert float(rows["alice"]["score"]) == 100 and float(rows["blank"]["score"]) == 0
    assert float(rows["bob"]["forward_kinematics"]) < POINTS["forward_kinematics"]


# ---- what the student saw on the way ----------------------------------------------

def _outputs(bundle: Path, notebook: str, grade_id_prefix: str = "", containing: str = ""):
    path = next((bundle / "notebooks").rglob(f"{notebook}*.ipynb"))
    cells = nbformat.read(path, as_version=4).cells
    return [output for cell in cells if cell.cell_type == "code"
            and cell.metadata.get("nbgrader", {}).get("grade_id", "").startswith(grade_id_prefix)
            and containing in cell.source for output in cell.get("outputs", [])]


def test_check_and_set_up_cells_print_rather_than_echo_a_value(students):
    alice = students["alice"]
    for path in student_robot.notebooks_of(alice):
        notebook = nbformat.read(path, as_version=4)
        for cell in notebook.cells:
            grade_id = cell.metadata.get("nbgrader", {}).get("grade_id", "")
            if cell.cell_type == "code" and (grade_id.startswith("check-") or "load_answers(" in cell.source):
                kinds = [o.output_type for o in cell.get("outputs", [])]
                assert "execute_result" not in kinds and "stream" in kinds, (path.name, grade_id)


def test_the_bonus_notebook_keeps_its_answers_with_the_others(students):
    notebooks = students["alice"] / "notebooks"
    assert (notebooks / "my-answers" / "gauss_newton_step.py").is_file()
    assert not (notebooks / "bonus" / "my-answers").exists()
    printed = "".join(o.get("text", "") for o in _outputs(students["alice"], "08", containing="load_answers("))
    assert "loaded 10 of your functions" in printed   # it found the ten from notebooks 2 to 7


def test_the_candy_wrapper_demo_twists_by_the_half_turn_it_talks_about(students):
    printed = "".join(o.get("text", "") for o in _outputs(students["alice"], "05", containing="set_angles(A)"))
    assert "twisted by 180°" in printed


def test_the_ik_scene_report_is_a_table_of_the_lamp_scenes(students):
    outputs = _outputs(students["alice"], "07", containing="ik_scene_report(")
    assert [o.output_type for o in outputs if o.output_type != "stream"] == []
    lines = "".join(o["text"] for o in outputs).splitlines()
    header, rows = lines[0], lines[1:]
    assert [row.split()[0] for row in rows] == ["desk-lamp-reachable", "desk-lamp-unreachable"]
    for row in rows:   # each number ends where its column's name ends
        for column in ("your energy", "exact optimum", "seconds"):
            end = header.index(column) + len(column)
            assert row[end - 1] != " " and (end == len(row) or row[end] == " "), (header, row)
