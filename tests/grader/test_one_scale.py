"""One scale everywhere, unwritten functions cheap and quiet, lateness from the workbook (issue 25).

* The grade has two parts, named alike in every output: the automatic score
  (the assignment functions, 100 points) and the written questions (graded by hand
  in nbgrader; their points summed from the notebooks' question cells).
* A function still the released stub: in nbgrader's test cell one line and
  no case built; in summary a "not written" count apart from wrong answers.
* summary's late penalty reads the workbook's ``timestamp.txt``, never the
  bonus's.

The equality of the score across the CLI, nbgrader and Gradescope is checked
on the real nbgrader course of tests/workbook/test_student_robot.py; the CPU a blank
submission's test cells cost is measured by
tests/benchmarks/bench_blank_autograde.py.
Design notes: docs/internals.md, section tests/grader/test_one_scale.py.
"""
import csv
import inspect
import io
import json
import re

import pytest

from autograder.grader import cli, nbgrader_checks, summary, written
from autograder.grader.cases import POINTS
from autograder.grader.grade import grade_submission
from conftest import REPO
from kinlib import assignment
from kinlib.assignment import ALL_FUNCTION_NAMES, FUNCTION_NAMES
from test_hostile_exports import _results

WRITTEN = written.written_max_score()
WRONG = "euler_angles_to_transform"   # written, and wrong: its cases fail
WRONG_ANSWER = "def euler_angles_to_transform(xzx):\n    raise ValueError('wrong on purpose')\n"


def _stub(name: str) -> str:
    """The released answer of ``name``: its signature, a body that raises NotImplementedError."""
    return f"def {name}{inspect.signature(getattr(assignment, name))}:\n    raise NotImplementedError()\n"


# ---- the written questions: points from the notebooks ---------------------------

def _questions_in_text(names) -> float:
    """The points of every ``%% question ID POINTS`` of notebooks/text/ (what build.py reads)."""
    return sum(float(points) for path in sorted((REPO / "notebooks" / "text").glob("0*.txt"))
               if path.name[:2] in names
               for points in re.findall(r"^%% question \S+ (\S+)", path.read_text(), re.M))


def test_the_written_questions_points_are_the_notebooks_question_cells():
    assert WRITTEN == _questions_in_text({"01", "02", "03", "04", "05", "06", "07"}) > 0
    assert (written.written_max_score("bonus") or 0.0) == _questions_in_text({"08"})
    # every graded code cell is an autograded test cell: the automatic part is the 100
    automatic = {}
    for folder in written.FOLDERS.values():
        for path in folder.glob("*.ipynb"):
            for cell in json.loads(path.read_text())["cells"]:
                meta = cell.get("metadata", {}).get("nbgrader", {})
                if written.is_automatic(cell):
                    assert not meta.get("solution"), meta["grade_id"]
                    automatic[meta["grade_id"]] = meta["points"]
    assert sum(p for g, p in automatic.items() if g.startswith("tests-")) == sum(POINTS.values()) == 100


def test_the_words_are_the_same_everywhere():
    assert written.scale_text(87.5, 100, 10.0) == ("automatic 87.5 / 100; written questions: graded by hand "
                                                   "in nbgrader (10 points)")
    assert written.scale_text(87.5, 100, 10.0, 8.0) == "automatic 87.5 / 100; written questions 8 / 10 (by hand)"
    assert written.written_text(None) == "written questions: graded by hand in nbgrader"   # no notebooks here


# ---- results.json, the CLI's table and grades.csv ----------------------------------

@pytest.fixture(scope="module")
def stubs_and_one_wrong(tmp_path_factory):
    """results.json of a .py with every function still the stub but one, written wrong.
    No budgets are measured (budgets={}): the stubs run nothing, the wrong one fails."""
    path = tmp_path_factory.mktemp("blank") / "answers.py"
    path.write_text("\n\n".join(_stub(name) for name in ALL_FUNCTION_NAMES if name != WRONG) + "\n\n"
                    + WRONG_ANSWER)
    return grade_submission(path, budgets={}).gradescope()


def test_results_json_says_the_automatic_score_and_the_written_questions_apart(stubs_and_one_wrong):
    results = stubs_and_one_wrong
    assert results["score"] == 0 and results["max_score"] == 100
    assert results["output"].splitlines()[0] == written.scale_text(0, 100, WRITTEN)
    assert results["extra_data"]["written_questions"] == {"max_score": WRITTEN, "graded": "by hand in nbgrader"}
    assert results["extra_data"]["not_written"] == [n for n in FUNCTION_NAMES if n != WRONG]
    assert WRONG not in results["extra_data"]["not_written"]


def test_the_cli_table_and_grades_csv_name_both_parts(stubs_and_one_wrong, tmp_path):
    table = cli._table([("blank", stubs_and_one_wrong)])
    header, row = table.splitlines()[0], table.splitlines()[2]
    assert header.split()[-2:] == ["auto", "bonus"] and row.split()[-2:] == ["0.0", "0.0"]
    assert "auto = the automatic score /100" in table
    assert table.splitlines()[-1] == f"written questions: graded by hand in nbgrader ({WRITTEN:g} points), " \
                                     "not in this table"
    (tmp_path / "blank").mkdir()
    (tmp_path / "blank" / "results.json").write_text(json.dumps(stubs_and_one_wrong))
    cli._write_csv(tmp_path)
    [row] = list(csv.DictReader(io.StringIO((tmp_path / "grades.csv").read_text())))
    assert (row["automatic_score"], row["automatic_max_score"]) == ("0.0", "100.0")
    assert (row["written_score"], row["written_max_score"]) == ("", str(WRITTEN))   # not graded here


# ---- nbgrader's test cell of an unwritten function: one line, nothing built --------

@pytest.fixture
def nothing_built(monkeypatch):
    """Counts what an unwritten function must not cost: building its cases (which runs the
    reference for the expected values) and timing the reference."""
    calls = []
    monkeypatch.setattr(nbgrader_checks, "cases_for", lambda *a, **k: calls.append(("cases_for", a)))
    monkeypatch.setattr(nbgrader_checks, "budgets_in_process",
                        lambda *a, **k: calls.append(("budgets_in_process", a)))
    return calls


def _defined(name: str, tmp_path):
    """``name`` still the released stub, defined from a file (as a kernel keeps a cell's source)."""
    cell = tmp_path / f"{name}.py"
    cell.write_text(f"@student\n{_stub(name)}")
    namespace = {"student": lambda function: function}
    exec(compile(cell.read_text(), str(cell), "exec"), namespace)
    return namespace[name]


@pytest.mark.parametrize("name", FUNCTION_NAMES)
def test_an_unwritten_function_prints_one_line_and_builds_no_case(name, tmp_path, capsys, nothing_built):
    assert nbgrader_checks.points(name, _defined(name, tmp_path)) == 0.0
    lines = capsys.readouterr().out.splitlines()
    assert lines == [f"{name}: 0 / {POINTS[name]:g} points: {name} is not written yet: its answer cell "
                     "still raises NotImplementedError; none of its cases ran"]
    assert nothing_built == []


def test_a_function_not_defined_at_all_is_one_line_too_and_check_raises_it(capsys, nothing_built):
    assert nbgrader_checks.points("line_search", None) == 0.0
    assert capsys.readouterr().out.splitlines() == [
        "line_search: 0 / 12 points: the submission does not define line_search(); none of its cases ran"]
    with pytest.raises(AssertionError, match="does not define line_search"):
        nbgrader_checks.check("line_search", None, show=False)
    assert nothing_built == []


# ---- summary: not written apart from wrong -----------------------------------------

def test_results_json_has_one_row_per_function_not_written_and_one_per_case_of_the_rest(stubs_and_one_wrong):
    rows = stubs_and_one_wrong["tests"]
    not_written = [n for n in FUNCTION_NAMES if n != WRONG]
    by_name = {row["name"]: row for row in rows}
    for name in not_written:
        assert [r["name"] for r in rows if r["name"].split("/")[0] == name] == [name]   # one row, the function's
        row = by_name[name]
        assert (row["score"], row["max_score"], row["status"], row["visibility"]) == (
            0.0, POINTS[name], "failed", "visible")
        assert row["output"].startswith(f"{name} is not written yet: its answer cell")
        assert row["output"].endswith("cases ran")
    # the wrong answer keeps its failed rows, one per case, as any written function
    wrong = [r for r in rows if r["name"].split("/")[0] == WRONG]
    assert len(wrong) > 1 and all("/" in r["name"] and r["status"] == "failed" for r in wrong)
    assert sum(r["max_score"] for r in rows) == pytest.approx(100)
    bonus = stubs_and_one_wrong["extra_data"]["bonus"]["tests"]
    assert bonus
    assert [r["name"] for r in bonus] == list(stubs_and_one_wrong["extra_data"]["bonus"]["not_written"])


def test_summary_counts_not_written_apart_and_leaves_it_out_of_the_failures(stubs_and_one_wrong):
    full = _results(100.0)
    for name, part in full["extra_data"]["by_function"].items():
        part["score"] = part["max_score"]
    numbers = summary.summarise({"blank": stubs_and_one_wrong, "full": full}, [])
    fk, euler = numbers["functions"]["forward_kinematics"], numbers["functions"][WRONG]
    assert (fk["not_written"], fk["written"], fk["mean"], fk["full"]) == (1, 1, 12.0, 1)   # full's alone
    assert (euler["not_written"], euler["written"], euler["mean"], euler["full"]) == (0, 2, 4.0, 1)
    assert numbers["most_failed"] and {case.split("/")[0] for case, _, _ in numbers["most_failed"]} == {WRONG}
    text = summary.report(numbers)
    [line] = [line for line in text.splitlines() if line.startswith("forward_kinematics ")]
    assert line.split()[1:] == ["12.00", "12", "1", "of", "1", "1"]
    assert "not written yet" not in text.split("failed most often:")[1]
    assert f"written questions: graded by hand in nbgrader ({WRITTEN:g} points), not in this summary" in text


# ---- summary: lateness from the workbook's timestamp, not the bonus's --------------

def test_the_late_penalty_reads_the_workbooks_timestamp_not_the_bonuses(tmp_path, capsys):
    """alice handed in the bonus at 14:11 and the workbook again at 14:29; the deadline was
    14:15: she is late by one started day (bonus/ sorts first: it was read instead)."""
    out, submitted = tmp_path / "out", tmp_path / "submitted"
    stamps = {"alice": {"workbook": "2026-12-20 14:29:00 UTC", "bonus": "2026-12-20 14:11:00 UTC"},
              "bob": {"workbook": "2026-12-20 14:00:00 UTC", "bonus": "2026-12-23 09:00:00 UTC"},
              "carol": {"bonus": "2026-12-20 14:00:00 UTC"}}   # no workbook timestamp: not penalised
    for student, by_assignment in stamps.items():
        for assignment_name, stamp in by_assignment.items():
            (submitted / student / assignment_name).mkdir(parents=True)
            (submitted / student / assignment_name / "timestamp.txt").write_text(stamp + "\n")
        (out / student).mkdir(parents=True)
        (out / student / "results.json").write_text(json.dumps(_results(80.0, str(submitted / student))))
    assert summary.main([str(out), "--due", "2026-12-20T14:15+00:00", "--late-penalty", "10"]) == 0
    rows = {row["student"]: row for row in csv.DictReader(io.StringIO((out / "lms.csv").read_text()))}
    assert rows["alice"]["submitted"] == "2026-12-20T14:29:00+00:00" and rows["alice"]["days_late"] == "1"
    assert float(rows["alice"]["final_automatic_score"]) == 72.0
    assert rows["bob"]["days_late"] == "0" and float(rows["bob"]["final_automatic_score"]) == 80.0
    assert rows["carol"]["submitted"] == "unknown (not penalised)"
    printed = capsys.readouterr().out   # the TA sees it without opening lms.csv
    assert ("late (due 2026-12-20 14:15 UTC, 10 % of the score per started day): 1 of 3 late, mean penalty "
            "10.0 % of their score; no time (not penalised): carol") in printed
    [alice] = [line.split() for line in printed.splitlines() if line.startswith("  alice ")]
    assert alice == ["alice", "2026-12-20", "14:29", "1", "80", "72"]


def test_a_submission_graded_as_the_workbook_folder_itself_reads_its_own_timestamp(tmp_path):
    folder = tmp_path / "submitted" / "alice" / "workbook"
    folder.mkdir(parents=True)
    (folder / "timestamp.txt").write_text("2026-12-21 09:00:00 UTC\n")
    assert summary.submitted_at(folder).isoformat() == "2026-12-21T09:00:00+00:00"
    assert summary.submitted_at(folder.parent) == summary.submitted_at(folder)
