"""Hostile inputs of ``summary`` and formulas in every CSV export (issue 24, D8).

Two attack families:

* **CSV injection** — a text that reaches a cell of a CSV file a TA opens in
  a spreadsheet (a roster's name or section, a student's folder name, a
  source path) and is a formula there: ``=HYPERLINK(...)``, ``+cmd|...``,
  ``@SUM(1)``, ``-2+3``. Every export is written with each such string in
  every text cell it takes from outside, then read back with the csv
  module: the cell is the original with a ``'`` in front, and the score
  columns are still numbers (autograder/grader/spreadsheet.py).
* **Input files that are not what they say** — a roster, results.json or
  timestamp.txt that is a FIFO, a symlink to /dev/zero, 2 GB, not UTF-8,
  not JSON, or holds a 200,000-character field: each is an error (or, for
  one student's results.json or timestamp.txt, a warning) naming the file,
  line and column, in one line on stderr, and the others are summarised
  as before (autograder/grader/input_files.py).

No grading here: the results.json files are written in the grader's format.
"""
import csv
import io
import json
import os
import subprocess
import sys
from datetime import datetime, timezone

import pytest

from autograder.grader import cli, similarity, spreadsheet, summary
from autograder.grader.cases import POINTS
from autograder.grader.written import written_max_score
from kinlib.assignment import FUNCTION_NAMES
from test_similarity import FK, own_fk, renamed
from test_summary import REPO, _scores

INJECTIONS = ['=HYPERLINK("http://x","y")', "=1+2", "+cmd|' /C calc'!A0", "@SUM(1)", "-2+3",
              "\t=1+2", "\r=1+2"]
DUE = "2026-12-20T23:59+00:00"


def _results(score: float, source: str = "") -> dict:
    """A results.json as the grader writes it (only what summary reads, in its format)."""
    by_function = {name: {"score": 0.0, "max_score": float(points)} for name, points in POINTS.items()}
    by_function[FUNCTION_NAMES[0]]["score"] = min(score, POINTS[FUNCTION_NAMES[0]])
    return {"score": score, "max_score": 100.0, "tests": [], "visibility": "visible", "output": "",
            "extra_data": {"by_function": by_function, "source": source}}


def _write_batch(out, scores: dict[str, float], sources: dict[str, str] | None = None):
    for name, score in scores.items():
        (out / name).mkdir(parents=True)
        (out / name / "results.json").write_text(json.dumps(_results(score, (sources or {}).get(name, ""))))


def _plain_csv(rows) -> str:
    """CSV text as an attacker writes it (no neutralising)."""
    text = io.StringIO()
    csv.writer(text).writerows(rows)
    return text.getvalue()


def _table(text: str) -> list[list[str]]:
    return list(csv.reader(io.StringIO(text, newline="")))


def _file_table(path) -> list[list[str]]:
    with open(path, newline="", encoding="utf-8") as file:   # a \r in a cell stays a \r
        return list(csv.reader(file))


def _neutralised(cell: str, original: str) -> bool:
    return cell == "'" + original


# ---- the rule itself ---------------------------------------------------------------

@pytest.mark.parametrize("text", INJECTIONS)
def test_a_text_cell_that_would_run_as_a_formula_gets_a_quote_and_nothing_else_changes(text):
    assert spreadsheet.safe_cell(text) == "'" + text
    assert spreadsheet.safe_cell("Lab A") == "Lab A" and spreadsheet.safe_cell("a=1") == "a=1"


@pytest.mark.parametrize("number", [0, 7, 81.5, -0.0, -3.25, 1e-12])
def test_numbers_stay_numbers(number):
    assert spreadsheet.safe_cell(number) is number
    [[cell]] = _table(spreadsheet.csv_text([[number]]))
    assert float(cell) == number


# ---- every export, every injection -------------------------------------------------

@pytest.fixture(scope="module")
def platform_exports(tmp_path_factory):
    """OUT/lms-canvas.csv and OUT/lms-moodle.csv of a batch whose roster has injection k
    in every field of student s<k> (summary run as the TA runs it, in-process)."""
    root = tmp_path_factory.mktemp("exports")
    out = root / "out"
    scores = {f"s{k}": 10.0 + k for k in range(len(INJECTIONS))}
    _write_batch(out, scores)
    canvas, moodle = root / "canvas.csv", root / "moodle.csv"
    canvas.write_text(_plain_csv([["student", "name", "canvas_id", "sis_user_id", "sis_login_id", "section"]]
                                 + [[f"s{k}", *[text] * 5] for k, text in enumerate(INJECTIONS)]))
    moodle.write_text(_plain_csv([["student", "email"]] + [[f"s{k}", text] for k, text in enumerate(INJECTIONS)]))
    assert summary.main([str(out), "--lms", "canvas", "--roster", str(canvas), "--assignment", "Workbook (5)",
                         "--due", DUE]) == 0
    assert summary.main([str(out), "--lms", "moodle", "--roster", str(moodle)]) == 0
    return out, scores


@pytest.mark.parametrize("k", range(len(INJECTIONS)), ids=[repr(t) for t in INJECTIONS])
def test_canvas_export_neutralises_every_roster_field_and_keeps_the_score_a_number(platform_exports, k):
    out, scores = platform_exports
    rows = _file_table(out / "lms-canvas.csv")
    assert rows[0] == summary.CANVAS_HEADER + ["Workbook (5)"]
    row = rows[1 + k]   # sorted by student: s0, s1, ...
    original = INJECTIONS[k].strip()   # the roster's fields are stripped when read
    assert all(_neutralised(cell, original) for cell in row[:5]), row
    assert float(row[5]) == scores[f"s{k}"]


@pytest.mark.parametrize("k", range(len(INJECTIONS)), ids=[repr(t) for t in INJECTIONS])
def test_moodle_export_neutralises_the_identifier_and_keeps_the_score_a_number(platform_exports, k):
    out, scores = platform_exports
    rows = _file_table(out / "lms-moodle.csv")
    assert rows[0] == ["Email address", "workbook"]
    assert _neutralised(rows[1 + k][0], INJECTIONS[k].strip()) and float(rows[1 + k][1]) == scores[f"s{k}"]


def test_the_platform_exports_change_no_honest_cell(platform_exports):
    out, scores = platform_exports
    assert _scores(out) == scores   # lms.csv: names and numbers as they were


@pytest.mark.parametrize("text", INJECTIONS, ids=repr)
def test_lms_csv_neutralises_a_student_name_and_keeps_every_number(tmp_path, text):
    due = datetime(2026, 12, 20, 23, 59, tzinfo=timezone.utc)
    source = tmp_path / "submitted"
    source.mkdir()
    (source / "timestamp.txt").write_text("2026-12-22 10:00:00 UTC\n")   # two started days late
    rows = _table(summary.lms_csv({text: _results(90.0, str(source)), "alice": _results(50.0)}, due, 10.0))
    assert rows[0] == ["student", "automatic_score", "automatic_max_score", "submitted", "days_late",
                       "late_penalty_percent", "final_automatic_score"]
    assert _neutralised(rows[1][0], text)
    assert [float(cell) for cell in rows[1][1:3] + rows[1][4:]] == [90.0, 100.0, 2, 20.0, 72.0]
    assert rows[2] == ["alice", "50.0", "100.0", "unknown (not penalised)", "0", "0.0", "50.0"]


@pytest.mark.parametrize("text", INJECTIONS, ids=repr)
def test_similarity_csv_neutralises_the_names_of_a_real_pair(text):
    hints = similarity.similar_pairs({text: {FK: own_fk()}, text + " (copy)": {FK: renamed(own_fk())}})
    rows = _table(similarity.similarity_csv(hints))
    assert rows[0] == similarity.CSV_HEADER
    [row] = rows[1:]
    assert sorted(row[:2]) == sorted(["'" + text, "'" + text + " (copy)"]) and row[2] == FK
    assert float(row[3]) == 1.0 and all(int(cell) > 0 for cell in row[4:])


@pytest.mark.parametrize("text", INJECTIONS, ids=repr)
def test_grades_csv_neutralises_a_folder_name_and_a_source_and_keeps_the_scores(tmp_path, text):
    folder = text.replace("/", "_")   # a folder name cannot hold a /
    _write_batch(tmp_path, {folder: 8.0}, {folder: text})
    cli._write_csv(tmp_path)
    header, row = _file_table(tmp_path / "grades.csv")
    assert header == cli.CSV_HEADER
    assert _neutralised(row[0], folder) and _neutralised(row[1], text)
    assert [float(cell) for cell in row[2:-2]] == [8.0, 100.0, 8.0] + [0.0] * (len(FUNCTION_NAMES) - 1) + [0.0]
    assert row[-2:] == ["", str(written_max_score())]   # written questions: not graded here


# ---- input files that are not what they say ---------------------------------------

def _summary(*args, timeout=120):
    """``python -m autograder summary ...`` in its own process: a hang ends at ``timeout``."""
    return subprocess.run([sys.executable, "-m", "autograder", "summary", *map(str, args)], cwd=REPO,
                          capture_output=True, text=True, timeout=timeout)


def _one_line_error(stderr: str, *words) -> str:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    assert all(word in lines[0] for word in words), stderr
    return lines[0]


def _hostile(path, kind: str):
    """Make ``path`` a FIFO, a symlink to /dev/zero, a 2 GB (sparse) file or a folder."""
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "zero":
        path.symlink_to("/dev/zero")
    elif kind == "2 GB":
        with open(path, "wb") as file:
            file.truncate(2 * 2**30)
    else:
        path.mkdir()


@pytest.fixture(scope="module")
def hostile_batch(tmp_path_factory):
    """A batch in which alice and bob are honest and late, and every other
    results.json or timestamp.txt is hostile; summarised once with --due, in its
    own process (a FIFO that blocked would end in a timeout, not a hung suite)."""
    root = tmp_path_factory.mktemp("hostile-batch")
    out, submitted = root / "out", root / "submitted"
    students = {"alice": 80.0, "bob": 60.0, "carol": 40.0, "dave": 20.0, "erin": 30.0, "fay": 50.0}
    for name in students:
        (submitted / name).mkdir(parents=True)
    _write_batch(out, students, {name: str(submitted / name) for name in students})
    (submitted / "alice" / "timestamp.txt").write_text("2026-12-21 10:00:00 UTC\n")   # 1 day late
    (submitted / "bob" / "timestamp.txt").write_text("2026-12-23 10:00:00 UTC\n")     # 3 days late
    _hostile(submitted / "carol" / "timestamp.txt", "fifo")
    _hostile(submitted / "dave" / "timestamp.txt", "zero")
    (submitted / "erin" / "timestamp.txt").write_text("\n  yesterday at noon\n")
    _hostile(submitted / "fay" / "timestamp.txt", "2 GB")
    for name, kind in (("fifo", "fifo"), ("zero", "zero"), ("huge", "2 GB"), ("folder", "folder")):
        (out / name).mkdir()
        _hostile(out / name / "results.json", kind)
    (out / "notjson").mkdir()
    (out / "notjson" / "results.json").write_text('{"score": 1,\n  "max_score": ]}')
    (out / "shape").mkdir()
    (out / "shape" / "results.json").write_text(json.dumps({**_results(5.0), "score": "=1+2"}))
    (out / "deep").mkdir()
    (out / "deep" / "results.json").write_text("[" * 100_000 + "]" * 100_000)
    done = _summary(out, "--due", DUE, "--late-penalty", "10")
    return out, submitted, done


def test_hostile_results_json_files_are_left_out_with_a_warning_naming_each(hostile_batch):
    out, _, done = hostile_batch
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    assert "7 results.json left out: they cannot be read" in done.stdout
    warnings = [line for line in done.stderr.splitlines() if "results.json" in line]
    expected = {"fifo": "a FIFO (named pipe), not a regular file", "zero": "a character device, not a regular file",
                "huge": f"{2 * 2**30} bytes, more than the {summary.MAX_RESULTS_BYTES}",
                "folder": "a folder, not a regular file", "notjson": "line 2, column 16: not JSON",
                "shape": "field 'score': not a number", "deep": "line 1, column 1: nested too deeply"}
    assert len(warnings) == len(expected), done.stderr
    for name, words in expected.items():
        [line] = [w for w in warnings if f"{out / name / 'results.json'}:" in w]
        assert line.startswith("warning: ") and words in line and line.endswith("; left out"), line


def test_hostile_timestamps_are_not_penalised_with_a_warning_and_the_honest_ones_are(hostile_batch):
    out, submitted, done = hostile_batch
    rows = {row["student"]: row for row in csv.DictReader(io.StringIO((out / "lms.csv").read_text()))}
    assert sorted(rows) == ["alice", "bob", "carol", "dave", "erin", "fay"]   # the hostile results left out
    assert (float(rows["alice"]["final_automatic_score"]), float(rows["bob"]["final_automatic_score"])) == (
        72.0, 42.0)
    expected = {"carol": "a FIFO (named pipe), not a regular file", "dave": "a character device",
                "erin": "line 2, column 3: not a time ('yesterday at'",
                "fay": f"{2 * 2**30} bytes, more than the {summary.MAX_TIMESTAMP_BYTES}"}
    for name, words in expected.items():
        assert rows[name]["submitted"] == "unknown (not penalised)" and rows[name]["final_automatic_score"] == \
            rows[name]["automatic_score"]
        [line] = [w for w in done.stderr.splitlines() if f"{submitted / name / 'timestamp.txt'}:" in w]
        assert words in line and line.endswith("that submission is not penalised"), line


@pytest.mark.parametrize("kind", ["fifo", "zero", "2 GB", "folder"])
def test_a_roster_that_is_no_regular_file_of_bounded_size_is_refused_naming_it(tmp_path, kind):
    out = tmp_path / "out"
    _write_batch(out, {"alice": 50.0})
    roster = tmp_path / "roster.csv"
    _hostile(roster, kind)
    if kind == "fifo":   # its own process: a blocked read would end in the timeout
        done = _summary(out, "--lms", "moodle", "--roster", roster)
        assert done.returncode == 2
        _one_line_error(done.stderr, f"error: {roster}: cannot read the roster: a FIFO")
        return
    with pytest.raises(summary.RosterError, match="cannot read the roster") as error:
        summary.read_roster(roster, "moodle")
    assert str(error.value).startswith(f"{roster}: ")


@pytest.mark.parametrize("text, where", [
    ("student,email\nalice,a@x\nbob," + "x" * 200_000 + "\n", "line 3, column 'email': 200000 characters"),
    ("student," + "e" * 131_073 + "\nalice,a@x\n", "line 1, column 2: 131073 characters"),
    ('student,email\nalice,"a@x\nbob,b@x\n' + "y" * 150_000 + "\n", "lines 2-4, column 'email': "),
])
def test_a_roster_field_over_the_csv_modules_limit_is_an_error_naming_line_and_column(tmp_path, capsys,
                                                                                      text, where):
    out = tmp_path / "out"
    _write_batch(out, {"alice": 50.0})
    roster = tmp_path / "roster.csv"
    roster.write_text(text)
    assert summary.main([str(out), "--lms", "moodle", "--roster", str(roster)]) == 2
    _one_line_error(capsys.readouterr().err, f"error: {roster}: {where}",
                    f"more than the {summary.MAX_FIELD_CHARACTERS}")
    assert not (out / "lms-moodle.csv").exists()


def test_a_roster_that_is_not_utf8_names_the_line_and_column(tmp_path):
    roster = tmp_path / "roster.csv"
    roster.write_bytes(b"\xef\xbb\xbfstudent,email\nalice,a@x\nbob,b\xe9@x\n")   # Latin-1, after a BOM
    with pytest.raises(summary.RosterError) as error:
        summary.read_roster(roster, "moodle")
    assert str(error.value) == f"{roster}: line 3, column 6: not UTF-8 text (byte 0xe9)"


@pytest.mark.parametrize("option, value, words", [
    ("--late-penalty", "-50", "argument --late-penalty: '-50' is not a percentage in [0, 100]"),
    ("--late-penalty", "150", "argument --late-penalty: '150' is not a percentage in [0, 100]"),
    ("--late-penalty", "nan", "argument --late-penalty: 'nan' is not a percentage in [0, 100]"),
    ("--late-penalty", "ten", "argument --late-penalty: 'ten' is not a percentage in [0, 100]"),
    ("--due", "tomorrow", "argument --due: 'tomorrow' is not an ISO 8601 time"),
    ("--due", "2026-13-40", "argument --due: '2026-13-40' is not an ISO 8601 time"),
])
def test_a_penalty_outside_0_to_100_or_a_bad_deadline_is_one_line_naming_the_argument(tmp_path, capsys,
                                                                                     option, value, words):
    _write_batch(tmp_path, {"alice": 50.0})
    with pytest.raises(SystemExit) as exit_status:
        summary.main([str(tmp_path), "--due", DUE, option, value])
    assert exit_status.value.code == 2
    _one_line_error(capsys.readouterr().err, "python -m autograder summary: error: " + words)
    assert not (tmp_path / "lms.csv").exists()   # nothing written with a penalty that raises scores


def test_a_negative_penalty_is_refused_when_called_from_code_too():
    late, due = datetime(2026, 12, 22, tzinfo=timezone.utc), datetime(2026, 12, 20, tzinfo=timezone.utc)
    with pytest.raises(ValueError, match=r"penalty_percent: -50 is not in \[0, 100\]"):
        summary.late(late, due, -50)
    assert summary.late(late, due, 100) == (2, 0.0)
