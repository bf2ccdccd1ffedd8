"""The pre-flight before ``nbgrader autograde``: no student is dropped by one notebook.

One course (``init_course``) and four students handed in at once, autograded by
nbgrader for real in one call after ``course preflight``:

* alice: notebooks 02 and 05, untouched since she saved them;
* trunc: the same, but 05 arrived truncated (half its bytes); my-answers/ has
  her functions (``@student`` saved them as she worked);
* oldcopy: 05 from an older release (its read-only cells numbered by position
  two lower, and its cell ids by position, as an old release did);
* lost: 05 is garbage and there is no my-answers/.

Each repaired student scores what the CLI gives on what they handed in,
function by function; the feedback says what happened; the originals are kept;
lost is listed "not autograded" and nbgrader has no partial score for them.
"""
import csv
import json
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from autograder.distribute import preflight
from autograder.grader import sandbox_check
from autograder.grader.cases import POINTS
from autograder.distribute.course import init_course
from autograder.distribute.nbgrader_course import course_environment, run_nbgrader
from autograder.distribute.release import ASSIGNMENT
from autograder.grader.submission import FELL_BACK
from conftest import REPO, require
import student_robot

EULER, SKINNING = "02-bones-and-euler-angles.ipynb", "05-skinning.ipynb"
FUNCTIONS = {EULER: "euler_angles_to_transform", SKINNING: "linear_blend_skinning"}
STUDENTS = ("alice", "trunc", "oldcopy", "lost")
NORMALS_ANSWER = "Blended normals are no longer unit length, so I renormalise them."


def _answers() -> dict:
    return student_robot.answer_sources(student_robot.SUBMISSIONS / "base_solution.py")


def _filled(release: Path, name: str) -> nbformat.NotebookNode:
    """A released notebook with its answer cell written (an independent correct solution)."""
    notebook = nbformat.read(release / name, as_version=4)
    function = FUNCTIONS[name]
    for cell in notebook.cells:
        if cell.metadata.get("nbgrader", {}).get("grade_id") == f"answer-{function}":
            cell.source = _answers()[function]
    return notebook


def _my_answers(folder: Path):
    """my-answers/NAME.py as ``@student`` saves them: the function without its decorator."""
    (folder / "my-answers").mkdir(parents=True)
    for function in FUNCTIONS.values():
        text = _answers()[function].replace("@student\n", "")
        text = text.rsplit("\nprint(", 1)[0] + "\n"
        (folder / "my-answers" / f"{function}.py").write_text(text)


def as_old_release(notebook: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """The notebook as an older release had it: its ``NOTEBOOK-N`` cells two lower (two
    cells fewer before them), every cell id by position."""
    stem = SKINNING[:-len(".ipynb")]
    for position, cell in enumerate(notebook.cells):
        meta = cell.metadata.get("nbgrader", {})
        grade_id = meta.get("grade_id", "")
        if grade_id.startswith(stem + "-"):
            meta["grade_id"] = f"{stem}-{int(grade_id.rsplit('-', 1)[1]) - 2}"
        cell.id = f"{stem}-{position}"
    return notebook


def _nbgrader_scores(root: Path, student: str) -> dict:
    from nbgrader.api import Gradebook
    with Gradebook("sqlite:///" + str(root / "gradebook.db"), course_id="kinematics-workbook") as book:
        return {grade.name[len("tests-"):]: grade.auto_score
                for notebook in book.find_submission(ASSIGNMENT, student).notebooks
                for grade in notebook.grades if grade.name.startswith("tests-")}


@pytest.fixture(scope="module")
def term(tmp_path_factory):
    """The course after preflight, autograde and generate_feedback, with the CLI's grades
    of the submissions as handed in (before preflight touched them)."""
    require(sandbox_check.probe().works, "bubblewrap does not work here")
    top = tmp_path_factory.mktemp("preflight")
    root = init_course(top / "course")
    release = root / "release" / ASSIGNMENT
    submitted = root / "submitted"
    folders = {student: submitted / student / ASSIGNMENT for student in STUDENTS}
    for student in ("alice", "trunc"):
        for name in (EULER, SKINNING):
            folders[student].mkdir(parents=True, exist_ok=True)
            nbformat.write(_filled(release, name), folders[student] / name)
        _my_answers(folders[student])
    whole = (folders["trunc"] / SKINNING).read_bytes()
    (folders["trunc"] / SKINNING).write_bytes(whole[:len(whole) // 2])
    folders["oldcopy"].mkdir(parents=True)
    old_copy = as_old_release(_filled(release, SKINNING))
    next(c for c in old_copy.cells if c.metadata.get("nbgrader", {}).get("grade_id") == "q-normals"
         ).source = NORMALS_ANSWER
    nbformat.write(old_copy, folders["oldcopy"] / SKINNING)
    folders["lost"].mkdir(parents=True)
    (folders["lost"] / SKINNING).write_bytes(b"\x00garbage{" * 100)
    handed_in = {student: (folder / SKINNING).read_bytes() for student, folder in folders.items()}

    copy = top / "as-handed-in"
    shutil.copytree(submitted, copy)
    cli = subprocess.Popen([sys.executable, "-m", "autograder", "grade", "--by-student", str(copy),
                            "--out", str(top / "cli"), "--quiet"], cwd=REPO,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    done = subprocess.run([sys.executable, "-m", "autograder", "course", "preflight",
                           "--assignment", ASSIGNMENT], cwd=root, capture_output=True, text=True,
                          timeout=300, env={**course_environment(root), "PYTHONPATH": str(REPO)})
    assert done.returncode == 0, done.stderr
    env = course_environment(root)
    autograded = run_nbgrader(["autograde", ASSIGNMENT], root, env, timeout=1800)
    run_nbgrader(["generate_feedback", ASSIGNMENT], root, env)
    _, cli_errors = cli.communicate(timeout=1200)
    assert cli.returncode == 0, cli_errors[-3000:]
    return {"root": root, "folders": folders, "handed_in": handed_in, "preflight": done.stdout,
            "log": autograded.stdout + autograded.stderr, "whole": whole,
            "cli": {s: json.loads((top / "cli" / s / "results.json").read_text()) for s in STUDENTS}}


def _cli_scores(results: dict) -> dict:
    return {name: part["score"] for name, part in results["extra_data"]["by_function"].items()}


def _report(term) -> dict:
    with open(term["root"] / preflight.REPORT, newline="") as file:
        return {(row["student"], row["notebook"]): row for row in csv.DictReader(file)}


# ---- what nbgrader gives each student ---------------------------------------------

def test_a_truncated_notebook_is_graded_from_my_answers_as_the_cli_grades_it(term):
    scores = _nbgrader_scores(term["root"], "trunc")
    assert scores == _cli_scores(term["cli"]["trunc"])
    assert scores["linear_blend_skinning"] == POINTS["linear_blend_skinning"]
    assert scores["euler_angles_to_transform"] == POINTS["euler_angles_to_transform"]


def test_an_old_release_copy_is_mapped_by_function_and_graded_as_the_cli_grades_it(term):
    scores = _nbgrader_scores(term["root"], "oldcopy")
    assert scores == _cli_scores(term["cli"]["oldcopy"])
    assert scores["linear_blend_skinning"] == POINTS["linear_blend_skinning"]


def test_an_old_copys_hand_graded_answer_is_moved_by_its_question_id(term):
    autograded = nbformat.read(term["root"] / "autograded" / "oldcopy" / ASSIGNMENT / SKINNING,
                               as_version=4)
    answer = next(c for c in autograded.cells if c.metadata.get("nbgrader", {}).get("grade_id") == "q-normals")
    assert answer.source == NORMALS_ANSWER


def test_the_repairs_harmed_no_honest_grade(term):
    scores = _nbgrader_scores(term["root"], "alice")
    assert scores == _cli_scores(term["cli"]["alice"])
    assert scores == {name: float(POINTS[name]) if name in FUNCTIONS.values() else 0.0 for name in POINTS}
    assert not (term["folders"]["alice"] / (SKINNING + preflight.ORIGINAL_SUFFIX)).exists()


def test_an_unrecoverable_student_is_listed_not_autograded_and_has_no_partial_score(term):
    from nbgrader.api import Gradebook, MissingEntry
    row = _report(term)[("lost", SKINNING)]
    assert row["action"] == preflight.NOT_AUTOGRADED
    assert "notebook 05 could not be read" in row["why"] and "my-answers/ has none" in row["why"]
    assert "lost: 05-skinning.ipynb: not autograded" in term["preflight"]
    aside = term["folders"]["lost"].with_name(ASSIGNMENT + preflight.NOT_AUTOGRADED_SUFFIX)
    assert (aside / SKINNING).read_bytes() == term["handed_in"]["lost"]   # kept as handed in
    assert row["why"] in (aside / preflight.WHY_FILE).read_text()
    with Gradebook("sqlite:///" + str(term["root"] / "gradebook.db"),
                   course_id="kinematics-workbook") as book:
        with pytest.raises(MissingEntry):
            book.find_submission(ASSIGNMENT, "lost")


# ---- what the student and the TA see ---------------------------------------------

def test_the_feedback_says_the_truncated_notebook_was_graded_from_my_answers(term):
    feedback = (term["root"] / "feedback" / "trunc" / ASSIGNMENT / "05-skinning.html").read_text()
    sentence = (f"notebook 05 could not be read (truncated JSON at byte {len(term['whole']) // 2}): "
                "graded from my-answers/")
    assert sentence in feedback
    assert _report(term)[("trunc", SKINNING)]["why"] == sentence


def test_the_feedback_of_an_old_copy_says_it_was_mapped(term):
    feedback = (term["root"] / "feedback" / "oldcopy" / ASSIGNMENT / "05-skinning.html").read_text()
    assert "notebook 05 was a copy of an older release" in feedback
    assert _report(term)[("oldcopy", SKINNING)]["action"] == preflight.MAPPED


def test_each_repaired_notebooks_original_is_kept_beside_it(term):
    for student in ("trunc", "oldcopy"):
        kept = term["folders"][student] / (SKINNING + preflight.ORIGINAL_SUFFIX)
        assert kept.read_bytes() == term["handed_in"][student], student
        assert _report(term)[(student, SKINNING)]["original kept as"] == str(kept)


def test_the_cli_marks_where_it_fell_back_to_my_answers(term):
    extra = term["cli"]["trunc"]["extra_data"]
    assert extra["answers_from_my_answers"] == {"unreadable": [f"{ASSIGNMENT}/{SKINNING}"],
                                                "functions": ["linear_blend_skinning"]}
    assert FELL_BACK in term["cli"]["trunc"]["output"]
    assert "answers_from_my_answers" not in term["cli"]["alice"]["extra_data"]


def _files(folder: Path) -> dict:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def test_a_second_preflight_changes_nothing_and_lists_the_same(term):
    before = _files(term["root"] / "submitted")
    findings = preflight.preflight(term["root"])
    assert _files(term["root"] / "submitted") == before
    assert [(f.student, f.notebook, f.action) for f in findings] == [
        ("lost", SKINNING, preflight.NOT_AUTOGRADED), ("oldcopy", SKINNING, preflight.MAPPED),
        ("trunc", SKINNING, preflight.REBUILT)]   # still listed, for the TA


# ---- without nbgrader -------------------------------------------------------------

def test_a_notebook_cut_off_anywhere_is_named_truncated_at_its_length(tmp_path):
    whole = (REPO / "notebooks" / "source" / SKINNING).read_bytes()
    whole = whole.replace(b"Bones move", "Bönes möve".encode())   # a cut may split a character
    path = tmp_path / SKINNING
    for cut in range(1, len(whole.rstrip()), 29):
        path.write_bytes(whole[:cut])
        assert preflight.damage(path)[0] == f"truncated JSON at byte {cut}", cut


def test_garbage_and_a_json_that_is_no_notebook_are_named_for_what_they_are(tmp_path):
    path = tmp_path / SKINNING
    path.write_bytes(b"\x00garbage{")
    assert preflight.damage(path)[0] == "invalid JSON at byte 0 (Expecting value)"
    path.write_text('{"cells": 3}')
    assert preflight.damage(path)[0].startswith("not valid nbformat")


def test_the_clis_table_marks_a_row_graded_from_my_answers():
    from autograder.grader import cli
    by_function = {"by_function": {name: {"score": 0.0, "max_score": float(points)}
                                   for name, points in POINTS.items()}}
    fell_back = {"score": 0.0, "extra_data": {**by_function, cli.FELL_BACK_KEY: {
        "unreadable": [SKINNING], "functions": ["linear_blend_skinning"]}}}
    honest = {"score": 0.0, "extra_data": by_function}
    rows = cli._table([("trunc", fell_back), ("alice", honest)]).splitlines()
    assert rows[2].startswith("trunc") and rows[2].endswith(FELL_BACK)
    assert rows[3].startswith("alice") and FELL_BACK not in rows[3]


def test_the_course_readme_names_the_preflight_before_autograde_and_what_to_do_on_a_new_release(tmp_path):
    from autograder.distribute.course import term_readme
    text = term_readme(tmp_path, "kinematics-workbook", 120, tmp_path)
    assert text.index("course preflight --assignment workbook") < text.index("nbgrader autograde workbook")
    assert "preflight.csv" in text
    release_changes = " ".join(text.split("## When the release changes after students fetched it", 1)[1].split())
    assert "nbgrader generate_assignment workbook --force" in release_changes
    assert "maps an old copy onto the current release" in release_changes
