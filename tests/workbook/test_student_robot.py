"""The path a student really walks, graded by every front end.

From a fresh student release (``build_release``): **alice** fills in every
answer with an independent correct solution and runs every notebook,
scratch cells and all; **bob** is alice with one bug in
``forward_kinematics``; **blank** hands in the release untouched. Each is
graded by the CLI and by a real nbgrader course with a Unix account per
student (``useradd`` as root, removed afterwards); Gradescope's
``run_autograder`` grades alice. The scores agree function by function:
alice 100 everywhere, bob loses points on forward_kinematics only, blank 0
with one "not written yet" line per function. Without root the nbgrader
tests skip (under CI=true they fail).
Design notes: docs/internals.md, section tests/workbook/test_student_robot.py.
"""
import csv
import json
import os
import pwd
import shutil
import stat
import subprocess
import sys
import tempfile
import zipfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import nbformat
import pytest

import student_robot
from autograder.grader.cases import POINTS
from autograder.distribute.course import EXCHANGE_MODES, closed_folders, init_course
from autograder.distribute.nbgrader_course import course_environment, run_nbgrader
from autograder.distribute.release import ASSIGNMENT, build_release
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


# ---- the three front ends: the CLI, Gradescope, nbgrader with three Unix accounts --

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
    build = subprocess.run([sys.executable, "-m", "autograder.distribute.gradescope.build", "--out", str(root),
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


@pytest.fixture(scope="module")
def accounts():
    """``(shared folder, {student: Unix user})``: three accounts of their own, homes in
    a folder under the temp dir that other users can reach (the exchange goes there
    too, as /srv/nbgrader/exchange would on a server). Removed afterwards, pass or fail."""
    require(os.geteuid() == 0 and all(shutil.which(tool) for tool in ("useradd", "userdel", "setpriv")),
            "students with Unix accounts of their own need root (useradd, userdel, setpriv)")
    shared = Path(tempfile.mkdtemp(prefix="kinlib-robot-"))
    try:
        os.chmod(shared, 0o755)
        closed = closed_folders(shared)
        require(not closed, f"students cannot reach {shared}: {closed} closed to other users")
        (shared / "home").mkdir(mode=0o755)
        users = student_robot.make_accounts(STUDENTS, shared / "home")
        try:
            yield shared, users
        finally:
            left = student_robot.remove_accounts(users.values())
            assert not left, f"userdel left these accounts: {left}"
    finally:
        shutil.rmtree(shared, ignore_errors=True)


def _students_bin(shared: Path) -> Path:
    """``bin/`` of the students' Python, made by ``course init --student-python SHARED/python``."""
    return shared / "python" / "bin"


def _student_nbgrader(user: str, arguments: list[str], shared: Path) -> subprocess.CompletedProcess:
    """``nbgrader ARGUMENTS --course COURSE`` run by ``user`` in their home, from the students'
    Python; no student id is given: nbgrader takes it from the Unix account."""
    home = Path(pwd.getpwnam(user).pw_dir)
    done = student_robot.as_student(user, ["nbgrader", *arguments, "--course", COURSE], home,
                                    _students_bin(shared))
    assert done.returncode == 0, (user, arguments, done.stdout, done.stderr)
    return done


def _hand_in(user: str, bundle: Path, config: Path, shared: Path):
    """``user`` fetches the workbook, works in the fetched folder (it then holds the
    notebooks and my-answers/ they saved, theirs) and submits it."""
    home = Path(pwd.getpwnam(user).pw_dir)
    jupyter = home / ".jupyter"   # where the course's student config goes on a server without /etc/jupyter
    jupyter.mkdir()
    shutil.copy(config, jupyter / "nbgrader_config.py")
    student_robot.give_to(jupyter, user)
    _student_nbgrader(user, ["fetch_assignment", ASSIGNMENT], shared)
    fetched = home / ASSIGNMENT
    assert sorted(p.name for p in fetched.glob("*.ipynb")) == sorted(
        p.name for p in (bundle / "notebooks").glob("*.ipynb"))
    for path in (bundle / "notebooks").iterdir():
        if path.name == "bonus":
            continue   # the bonus is nbgrader's second assignment
        target = fetched / path.name
        shutil.rmtree(target, ignore_errors=True) if target.is_dir() else None
        (shutil.copytree if path.is_dir() else shutil.copy)(path, target)
    student_robot.give_to(fetched, user)
    _student_nbgrader(user, ["submit", ASSIGNMENT], shared)


def _nbgrader(students, course, accounts) -> dict:
    """A real nbgrader course, each student in their own Unix account:
    ``{"scores": {student: {function: score}}, ...}`` with what the exchange and
    the instructor's commands showed on the way."""
    from nbgrader.api import Gradebook

    shared, users = accounts
    exchange = shared / "exchange"
    root, made = course
    made.result()
    env = course_environment(root)
    run_nbgrader(["release_assignment", ASSIGNMENT, "--force"], root, env)
    # The class list, by login names, as a TA imports it (one command, not one per student).
    (root / "students.csv").write_text("id,first_name,last_name\n" + "".join(
        f"{users[student]},{student.title()},Robot\n" for student in students))
    run_nbgrader(["db", "student", "import", "students.csv"], root, env)
    for student, bundle in students.items():
        _hand_in(users[student], bundle, root / "student_nbgrader_config.py", shared)
    inbound = exchange / COURSE / "inbound"
    submissions = {path.name: pwd.getpwuid(path.stat().st_uid).pw_name for path in inbound.iterdir()}
    peek = student_robot.as_student(users["bob"], ["ls", str(inbound)], shared, _students_bin(shared))
    collected = run_nbgrader(["collect", ASSIGNMENT], root, env)
    autograded = run_nbgrader(["autograde", ASSIGNMENT], root, env, timeout=1800)
    scores = {}
    with Gradebook("sqlite:///" + str(root / "gradebook.db"), course_id=COURSE) as book:
        for student in students:
            grades = [g for notebook in book.find_submission(ASSIGNMENT, users[student]).notebooks
                      for g in notebook.grades if g.name.startswith("tests-")]
            scores[student] = {g.name[len("tests-"):]: g.score for g in grades}
    modes = {relative: stat.S_IMODE((exchange / relative.format(course=COURSE)).stat().st_mode)
             for relative in EXCHANGE_MODES}
    return {"scores": scores, "submissions": submissions, "peek": peek, "modes": modes,
            "collect_log": collected.stdout + collected.stderr, "users": users,
            "autograde_log": autograded.stdout + autograded.stderr,
            "submitted": {student: root / "submitted" / users[student] / ASSIGNMENT for student in students}}


@pytest.fixture(scope="module")
def launched(students, tmp_path_factory, course_data):
    """The CLI and Gradescope grading, started in the background (they are child
    processes, independent of each other and of the nbgrader course, so on two
    cores they overlap): ``(folder, {front end: future of its results})``."""
    root = tmp_path_factory.mktemp("graded")
    with ThreadPoolExecutor(max_workers=2) as pool:
        yield root, {
            "cli": pool.submit(_cli, students, root / "cli"),
            # Gradescope's own path (zip, run_autograder, /autograder layout) for one
            # student: bob and blank are graded the same by the CLI and nbgrader.
            "gradescope": pool.submit(_gradescope, {"alice": students["alice"]}, root / "gradescope",
                                      course_data)}


@pytest.fixture(scope="module")
def graded(launched):
    root, futures = launched
    return {**{name: future.result() for name, future in futures.items()}, "out": root / "cli"}


@pytest.fixture(scope="module")
def course(accounts, tmp_path_factory):
    """``(folder, future)``: the nbgrader course as ``course init DIR --exchange
    SHARED/exchange --student-python SHARED/python`` makes it (the students' Python is
    a venv there, not the grader's), made in the background while the students work."""
    shared, _ = accounts
    root = tmp_path_factory.mktemp("nbgrader") / "course"
    with ThreadPoolExecutor(max_workers=1) as pool:
        yield root, pool.submit(init_course, root, COURSE, exchange=shared / "exchange",
                                student_python=shared / "python")


@pytest.fixture(scope="module")
def nbgrader(accounts, course, students, launched):
    # In this order: the course is made while the students work, and the CLI and
    # Gradescope grade while nbgrader does.
    return _nbgrader(students, course, accounts)


def _by_function(results: dict) -> dict:
    return {name: part["score"] for name, part in results["extra_data"]["by_function"].items()}


# ---- nbgrader, each student in a Unix account of their own -------------------------
# (first: nbgrader runs while the CLI and Gradescope grade in the background)

def test_nbgrader_gives_each_student_the_clis_grades_function_by_function(nbgrader, graded):
    scores = nbgrader["scores"]
    assert scores["alice"] == {name: float(points) for name, points in POINTS.items()}
    assert scores["bob"] == _by_function(graded["cli"]["bob"])   # forward_kinematics only (above)
    assert scores["blank"] == {name: 0.0 for name in POINTS}


def test_each_submission_is_named_by_and_owned_by_the_account_that_submitted_it(nbgrader):
    users = nbgrader["users"]
    # No student id was given: nbgrader named each submission by the submitting account.
    assert sorted(owner for owner in nbgrader["submissions"].values()) == sorted(users.values())
    for name, owner in nbgrader["submissions"].items():
        assert name.startswith(f"{owner}+{ASSIGNMENT}+"), (name, owner)
    assert "cheating attempt" not in nbgrader["collect_log"]   # collect's owner check
    for student, folder in nbgrader["submitted"].items():
        notebooks = sorted(p.name for p in folder.glob("*.ipynb"))
        assert len(notebooks) == 7, (student, notebooks)
    assert (nbgrader["submitted"]["alice"] / "my-answers" / "forward_kinematics.py").is_file()


def test_the_exchange_has_nbgraders_modes_and_hides_submissions_from_other_students(nbgrader):
    assert nbgrader["modes"] == {relative: mode for relative, (mode, _) in EXCHANGE_MODES.items()}
    peek = nbgrader["peek"]   # bob lists the inbound folder
    assert peek.returncode != 0 and "Permission denied" in peek.stderr, (peek.stdout, peek.stderr)


def test_students_run_the_courses_python_with_kinlib_and_nbgrader_but_no_autograder(nbgrader, accounts):
    """What course init --student-python made, run by a student account: the venv's own
    Python (not the grader's), with the workbook's kinlib and nbgrader, no autograder."""
    shared, users = accounts
    probe = ("import importlib.util, sys, kinlib, nbgrader, pythreejs\n"
             "print(sys.prefix)\nprint(kinlib.__file__)\n"
             "print(importlib.util.find_spec('autograder'))")
    done = student_robot.as_student(users["alice"], ["python", "-c", probe], shared, _students_bin(shared))
    assert done.returncode == 0, done.stderr
    prefix, kinlib_file, autograder = done.stdout.split()
    assert Path(prefix) == shared / "python" and Path(kinlib_file).is_relative_to(shared / "python")
    assert autograder == "None"
    assert stat.S_IMODE((shared / "python").stat().st_mode) == 0o755
    assert stat.S_IMODE((shared / "python" / "bin").stat().st_mode) == 0o755
    readme = (nbgrader["submitted"]["alice"].parents[2] / "README.md").read_text()
    assert str(shared / "python" / "bin") in readme   # the course's README tells the TA


# ---- the CLI and Gradescope --------------------------------------------------------

def test_a_correct_release_filled_in_by_hand_scores_100_in_the_cli_and_gradescope(graded):
    full = {name: float(points) for name, points in POINTS.items()}
    assert _by_function(graded["cli"]["alice"]) == full
    assert graded["cli"]["alice"]["score"] == 100
    assert _by_function(graded["gradescope"]["alice"]) == full
    assert graded["gradescope"]["alice"]["score"] == 100


def test_a_bug_in_forward_kinematics_costs_forward_kinematics_only(graded):
    cli = _by_function(graded["cli"]["bob"])
    assert 0 <= cli["forward_kinematics"] < POINTS["forward_kinematics"]
    assert {n: s for n, s in cli.items() if n != "forward_kinematics"} == {
        n: float(p) for n, p in POINTS.items() if n != "forward_kinematics"}


def test_the_untouched_release_scores_0_with_one_line_per_function_saying_it_is_not_written(graded):
    results = graded["cli"]["blank"]
    assert results["score"] == 0
    lines = results["output"].splitlines()
    for name in POINTS:
        said = [line for line in lines if line.startswith(f"{name}: ")]
        assert len(said) == 1 and "not written yet" in said[0], (name, said)
    assert "Traceback" not in results["output"]


def test_loading_problems_are_said_once_not_once_per_case(graded):
    for student in STUDENTS:
        results = graded["cli"][student]
        assert "Traceback" not in json.dumps(results["tests"])
        assert all(len(test["output"]) < 2000 for test in results["tests"])


def test_the_batch_csv_lists_each_student_with_their_score(graded):
    with open(graded["out"] / "grades.csv") as file:
        rows = {row["submission"]: row for row in csv.DictReader(file)}
    assert float(rows["alice"]["automatic_score"]) == 100 and float(rows["blank"]["automatic_score"]) == 0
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
    assert f"loaded {len(POINTS)} of your functions" in printed   # every one of notebooks 2 to 7


def test_the_candy_wrapper_demo_twists_by_the_half_turn_it_talks_about(students):
    printed = "".join(o.get("text", "") for o in _outputs(students["alice"], "05", containing="set_angles(A)"))
    assert "bone 8, twisted by θ1 = 180°" in printed   # the bone and the half turn the text names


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


# ---- one scale: the automatic score alike everywhere, the written questions apart --

def _by_hand_and_exported(nbgrader) -> dict:
    """The TA grades alice's written answers by hand, half their points each (as the
    Formgrader stores it); bob's first one is still to be graded (as nbgrader records an
    answer that differs from the release). Then the workbook's exporter runs:
    ``{student: exported row}`` of the workbook assignment. (The robot writes no answer
    to a question, so nbgrader's autograde gave each 0 itself, with nothing to grade.)"""
    from nbgrader.api import Gradebook

    root = nbgrader["submitted"]["alice"].parents[2]
    with Gradebook("sqlite:///" + str(root / "gradebook.db"), course_id=COURSE) as book:
        questions = {}
        for student in ("alice", "bob"):
            submission = book.find_submission(ASSIGNMENT, nbgrader["users"][student])
            questions[student] = [grade for notebook in submission.notebooks for grade in notebook.grades
                                  if grade.cell_type == "markdown"]
            assert all(not g.needs_manual_grade and g.score == 0 for g in questions[student]), student
        for grade in questions["alice"]:
            grade.manual_score = grade.max_score / 2
        questions["bob"][0].auto_score, questions["bob"][0].needs_manual_grade = None, True
        book.db.commit()
    exported = root / "export.csv"
    run_nbgrader(["export", "--exporter=autograder.grader.nbgrader_export.WorkbookExport", "--to",
                  str(exported)], root, course_environment(root))
    by_user = {user: student for student, user in nbgrader["users"].items()}
    return {by_user[row["student_id"]]: row for row in csv.DictReader(open(exported))
            if row["assignment"] == ASSIGNMENT}


def test_the_automatic_score_is_the_same_in_every_front_end_and_the_written_questions_apart(nbgrader,
                                                                                            graded):
    from autograder.grader.written import scale_text, written_max_score

    exported = _by_hand_and_exported(nbgrader)
    cli, gradescope = graded["cli"], graded["gradescope"]
    for student in STUDENTS:   # nbgrader's export, the CLI (and Gradescope for alice): one number
        assert float(exported[student]["automatic_score"]) == cli[student]["score"], student
        assert float(exported[student]["automatic_max_score"]) == cli[student]["max_score"] == 100
    assert gradescope["alice"]["score"] == cli["alice"]["score"] == 100
    written = written_max_score()
    assert float(exported["alice"]["written_max_score"]) == written == \
        cli["alice"]["extra_data"]["written_questions"]["max_score"]
    assert float(exported["alice"]["written_score"]) == written / 2   # what the TA gave by hand
    assert (exported["blank"]["written_score"], exported["blank"]["written_to_grade"]) == ("0.0", "0")
    assert (exported["bob"]["written_score"], exported["bob"]["written_to_grade"]) == ("", "1")   # no 0 yet
    # the same words: the CLI knows the written questions' points; Gradescope's zip has no notebooks
    assert cli["alice"]["output"].splitlines()[0] == scale_text(100, 100, written)
    assert gradescope["alice"]["output"].splitlines()[0] == scale_text(100, 100, None)


def test_the_blank_submission_gets_one_line_per_function_in_nbgrader(nbgrader):
    root = nbgrader["submitted"]["blank"].parents[2]
    folder = root / "autograded" / nbgrader["users"]["blank"] / ASSIGNMENT
    printed = {}
    for path in sorted(folder.glob("*.ipynb")):
        for cell in nbformat.read(path, as_version=4).cells:
            grade_id = cell.metadata.get("nbgrader", {}).get("grade_id", "")
            if grade_id.startswith("tests-"):
                printed[grade_id[len("tests-"):]] = "".join(
                    o.get("text", "") for o in cell.outputs if o.output_type == "stream").splitlines()
    assert sorted(printed) == sorted(POINTS)
    for name, lines in printed.items():
        assert lines == [f"{name}: 0 / {POINTS[name]} points: {name} is not written yet: its answer cell "
                         "still raises NotImplementedError; none of its cases ran"], (name, lines)


# ---- nbgrader's checksums: quiet for untouched test cells, loud for edited ones ----
# (last in this file: the edited submission is a fourth student, removed again)

def test_untouched_test_cells_autograde_without_a_checksum_warning(nbgrader):
    # nbgrader compares each read-only cell with the checksum it stored at
    # generate_assignment; no student here edited a test cell (blank touched nothing).
    log = nbgrader["autograde_log"]
    assert "Autograding" in log or "autograd" in log.lower(), log[-2000:]
    assert "checksum" not in log.lower(), [line for line in log.splitlines() if "checksum" in line.lower()]


def test_an_edited_test_cell_is_warned_about_and_put_back_from_the_source(nbgrader):
    """The attack: blank's submission with notebook 02's test cell replaced by its full
    marks. nbgrader warns, puts the source's cell back (which autograde then gives the
    grader's call), and the cell scores 0."""
    from nbgrader.api import Gradebook

    from autograder.grader.nbgrader_test_cells import autograde_source

    root = nbgrader["submitted"]["blank"].parents[2]
    env = course_environment(root)
    notebook = "02-bones-and-euler-angles"
    grade_id = "tests-euler_angles_to_transform"
    edited = root / "submitted" / "edited-test-cell" / ASSIGNMENT
    shutil.copytree(nbgrader["submitted"]["blank"], edited)
    path = edited / f"{notebook}.ipynb"
    submitted = nbformat.read(path, as_version=4)
    [cell] = [c for c in submitted.cells if c.metadata.get("nbgrader", {}).get("grade_id") == grade_id]
    released_source = cell.source
    cell.source = f"{float(POINTS['euler_angles_to_transform'])}  # full marks"
    nbformat.write(submitted, path)
    try:
        done = run_nbgrader(["autograde", ASSIGNMENT, "--student", "edited-test-cell", "--notebook", notebook],
                            root, env, timeout=900)
        warnings = [line for line in (done.stdout + done.stderr).splitlines() if "checksum" in line.lower()]
        assert len(warnings) == 1 and grade_id in warnings[0], warnings
        autograded = nbformat.read(root / "autograded" / "edited-test-cell" / ASSIGNMENT / f"{notebook}.ipynb",
                                   as_version=4)
        [back] = [c for c in autograded.cells if c.metadata.get("nbgrader", {}).get("grade_id") == grade_id]
        assert back.source == autograde_source("euler_angles_to_transform", released_source.splitlines()[0])
        with Gradebook("sqlite:///" + str(root / "gradebook.db"), course_id=COURSE) as book:
            grades = {g.name: g.score for g in book.find_submission_notebook(
                notebook, ASSIGNMENT, "edited-test-cell").grades}
        assert grades[grade_id] == 0.0
    finally:
        run_nbgrader(["db", "student", "remove", "edited-test-cell", "--force"], root, env)
        shutil.rmtree(root / "submitted" / "edited-test-cell", ignore_errors=True)
        shutil.rmtree(root / "autograded" / "edited-test-cell", ignore_errors=True)
    # and it harmed no one else: the honest students' grades are as before
    with Gradebook("sqlite:///" + str(root / "gradebook.db"), course_id=COURSE) as book:
        alice = {g.name[len("tests-"):]: g.score for nb in book.find_submission(
            ASSIGNMENT, nbgrader["users"]["alice"]).notebooks for g in nb.grades if g.name.startswith("tests-")}
    assert alice == nbgrader["scores"]["alice"]
