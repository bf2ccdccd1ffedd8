"""The class summary after a real batch: similarity hints, Canvas and Moodle exports.

Three students hand in forward_kinematics only: alice her own, bob alice's
copied with his variable names and comments, carol one written in another
way. They are graded by the CLI (``--by-student``), then summarised.
"""
import csv
import io
import json
import subprocess
import sys

import pytest

from autograder.grader import summary
from test_similarity import other_fk, own_fk, renamed

REPO = summary.Path(__file__).resolve().parents[2]


def _run(*args, timeout=1800):
    return subprocess.run([sys.executable, "-m", "autograder", *map(str, args)], cwd=REPO,
                          capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def batch(tmp_path_factory):
    root = tmp_path_factory.mktemp("class")
    submitted = root / "submitted"
    for student, code in (("alice", own_fk()), ("bob", renamed(own_fk())), ("carol", other_fk())):
        (submitted / student / "workbook").mkdir(parents=True)
        (submitted / student / "workbook" / "answers.py").write_text("import numpy as np\n\n\n" + code)
    out = root / "out"
    graded = _run("grade", "--by-student", submitted, "--out", out, "--quiet")
    assert graded.returncode == 0, graded.stderr
    return root, out


def test_the_copied_pair_is_flagged_for_a_human_and_the_scores_are_untouched(batch):
    root, out = batch
    grades_before = (out / "grades.csv").read_text()
    results_before = {p: p.read_text() for p in out.glob("*/results.json")}
    done = _run("summary", out, timeout=600)
    assert done.returncode == 0, done.stderr
    section = done.stdout.split("similar answers")[1]
    assert "for a human to read; not a verdict, never scored" in section
    assert "alice ~ bob: forward_kinematics 1.00" in section
    assert "carol" not in section.split("pairs with")[1]
    rows = list(csv.DictReader(io.StringIO((out / "similarity.csv").read_text())))
    assert [(r["student_a"], r["student_b"], r["function"], r["score"]) for r in rows] == [
        ("alice", "bob", "forward_kinematics", "1.0000")]
    assert (out / "grades.csv").read_text() == grades_before   # never scored
    assert {p: p.read_text() for p in out.glob("*/results.json")} == results_before
    again = _run("summary", out, timeout=600)
    assert again.stdout == done.stdout and (out / "similarity.csv").read_bytes().decode() == (
        summary.similarity.similarity_csv(summary.similarity.similar_pairs(
            summary.class_answers(summary.read_batch(out)[0])[0])))


def test_a_submission_whose_source_is_gone_is_said_not_compared(batch, tmp_path):
    _, out = batch
    copy = tmp_path / "out"
    for folder in out.iterdir():
        if folder.is_dir() and not folder.name.startswith("."):
            (copy / folder.name).mkdir(parents=True)
            results = json.loads((folder / "results.json").read_text())
            if folder.name == "carol":
                results["extra_data"]["source"] = str(tmp_path / "gone")
            (copy / folder.name / "results.json").write_text(json.dumps(results))
    done = _run("summary", copy, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "not compared (their source could not be read again): carol" in done.stdout


def _scores(out):
    return {row["student"]: float(row["automatic_score"])
            for row in csv.DictReader(io.StringIO((out / "lms.csv").read_text()))}


def test_canvas_export_from_a_roster(batch, tmp_path):
    _, out = batch
    roster = tmp_path / "roster.csv"
    roster.write_text("student,name,canvas_id,sis_user_id,sis_login_id,section\n"
                      '"alice","Liddell, Alice",101,S-1,aliddell,Lab A\n'
                      "bob,Bob Builder,102,S-2,bbuilder,Lab B\n"
                      "dora,Dora Explorer,104,S-4,dexplorer,Lab A\n")   # carol is not in it
    done = _run("summary", out, "--lms", "canvas", "--roster", roster, "--assignment", "Workbook (5501)",
                timeout=600)
    assert done.returncode == 0, done.stderr
    assert "not in the roster" in done.stdout and "left out of lms-canvas.csv: carol" in done.stdout
    rows = list(csv.reader(io.StringIO((out / "lms-canvas.csv").read_text())))
    scores = _scores(out)
    assert rows == [["Student", "ID", "SIS User ID", "SIS Login ID", "Section", "Workbook (5501)"],
                    ["Liddell, Alice", "101", "S-1", "aliddell", "Lab A", str(scores["alice"])],
                    ["Bob Builder", "102", "S-2", "bbuilder", "Lab B", str(scores["bob"])]]
    assert scores["alice"] > 0


def test_moodle_export_by_email(batch, tmp_path):
    _, out = batch
    roster = tmp_path / "roster.csv"
    roster.write_text("student,email\nalice,alice@uni.example\nbob,bob@uni.example\ncarol,carol@uni.example\n")
    done = _run("summary", out, "--lms", "moodle", "--roster", roster, timeout=600)
    assert done.returncode == 0, done.stderr
    scores = _scores(out)
    assert (out / "lms-moodle.csv").read_text().splitlines() == ["Email address,workbook"] + [
        f"{student}@uni.example,{scores[student]}" for student in ("alice", "bob", "carol")]


@pytest.mark.parametrize("text, lms, message", [
    ("student,name,canvas_id,sis_user_id,section\nalice,A,1,S,L\n", "canvas",
     "line 1: no column 'sis_login_id'"),
    ("student,name,canvas_id,sis_user_id,sis_login_id,section\nalice,A,1,S,a,L\nbob,,2,S,b,L\n", "canvas",
     "line 3, column 'name': empty"),
    ("student,email\nalice,a@x\nalice,b@x\n", "moodle", "line 3, column 'student': 'alice' is already on line 2"),
    ("student,mail\nalice,a@x\n", "moodle", "no column 'email or idnumber or username'"),
    ("student,email\nalice,a@x,extra\n", "moodle", "line 2: more fields than the header's 2 columns"),
    ("student,email\n", "moodle", "no students"),
])
def test_a_bad_roster_is_refused_naming_the_file_line_and_column(tmp_path, text, lms, message):
    roster = tmp_path / "my-roster.csv"
    roster.write_text(text)
    with pytest.raises(summary.RosterError) as error:
        summary.read_roster(roster, lms)
    assert str(error.value).startswith(f"{roster}: ") and message in str(error.value), str(error.value)


def test_the_summary_refuses_a_platform_without_a_roster_and_says_what_to_fill_in(tmp_path):
    (tmp_path / "out").mkdir()
    done = _run("summary", tmp_path / "out", "--lms", "canvas", timeout=120)
    assert done.returncode == 2 and "--lms canvas needs --roster" in done.stderr
    helped = _run("summary", "--help", timeout=120)
    assert "canvas_id" in helped.stdout and "Identify user by" in helped.stdout
    missing = _run("summary", tmp_path / "out", "--lms", "moodle", "--roster", tmp_path / "none.csv", timeout=120)
    assert missing.returncode == 2 and f"{tmp_path / 'none.csv'}: cannot read the roster" in missing.stderr
