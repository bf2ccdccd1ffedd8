"""A class at a glance: ``python -m autograder summary OUT``.

Reads every ``OUT/<name>/results.json`` (and ``not-graded.json``) a batch
wrote and prints: how many were graded, not graded and failed by the grader;
the scale (the automatic score out of 100; the written questions are graded
by hand in nbgrader); per function the "not written" count, the mean score
and the full marks; the cases failed most often with their most common
feedback line; cases out of CPU budget; with ``--due`` the late submissions
and their penalty; a histogram of the scores (also ``OUT/summary.png``).

It writes ``OUT/lms.csv`` (the automatic score per graded submission), with
``--lms canvas|moodle`` and ``--roster`` that platform's import file, and
``OUT/similarity.csv``: hints for a human, never a verdict nor scored
(``autograder.grader.similarity``). Nothing here changes results.json or
grades.csv. Every file read is bounded and checked (``input_files``), every
CSV written goes through ``spreadsheet.csv_text`` (no cell runs as a formula).
Design notes: docs/internals.md, section autograder/grader/summary.py.
"""
from __future__ import annotations

import argparse
import csv
import io
import json
import math
import os
import sys
from collections import Counter
from datetime import datetime, timezone
from pathlib import Path

from kinlib.assignment import FUNCTION_NAMES

from . import similarity
from .batch import write_atomically
from .input_files import InputFileError, read_text
from .release import ASSIGNMENT
from .spreadsheet import csv_text
from .submission import SubmissionError, read_submission
from .written import AUTOMATIC_COLUMNS, written_max_score, written_text

BINS = 10   # histogram bins of 10 points
# The largest input files read. A results.json is about 40 KB, at most about 1 MB (150
# cases, each with 5,000 characters of printed output and its feedback); a roster is a
# line of names and ids (~100 bytes) per student, so 16 MB is over 100,000 students;
# nbgrader's timestamp.txt is one line. Anything larger is not such a file, and reading
# it whole stays bounded.
MAX_RESULTS_BYTES = 16 * 2**20
MAX_ROSTER_BYTES = 16 * 2**20
MAX_TIMESTAMP_BYTES = 4096
MAX_FIELD_CHARACTERS = 1000   # a roster's field: a name, an id, a section


def _json_error(path: Path, error: json.JSONDecodeError) -> InputFileError:
    return InputFileError(f"{path}: line {error.lineno}, column {error.colno}: not JSON ({error.msg})")


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _results_problem(results) -> str | None:
    """What makes ``results`` no results.json summary can use (None: nothing)."""
    if not isinstance(results, dict):
        return "not a JSON object"
    for key in ("score", "max_score"):
        if not _is_number(results.get(key)):
            return f"field {key!r}: not a number"
    extra = results.get("extra_data")
    if not isinstance(extra, dict) or not isinstance(extra.get("by_function"), dict):
        return "field 'extra_data.by_function': missing or not an object"
    for name, part in extra["by_function"].items():
        if not isinstance(part, dict) or not all(_is_number(part.get(k, 0.0)) for k in ("score", "max_score")):
            return f"field 'extra_data.by_function.{name}': not a score and max_score"
    if not isinstance(extra.get("source", ""), str):
        return "field 'extra_data.source': not a path"
    not_written = extra.get("not_written", [])
    if not isinstance(not_written, list) or not all(isinstance(name, str) for name in not_written):
        return "field 'extra_data.not_written': not a list of function names"
    tests = results.get("tests", [])
    if not isinstance(tests, list) or not all(
            isinstance(t, dict) and isinstance(t.get("name"), str)
            and all(isinstance(t.get(k, ""), str) for k in ("status", "output")) for t in tests):
        return "field 'tests': not a list of tests with a name, a status and an output"
    return None


def read_results(path: Path) -> dict:
    """A results.json (or not-graded.json) the grader wrote; raises InputFileError naming
    the file (and the line and column, or the field) when it is not one."""
    text = read_text(path, MAX_RESULTS_BYTES, path.name)
    try:
        results = json.loads(text)
    except json.JSONDecodeError as error:
        raise _json_error(path, error) from None
    except RecursionError:
        raise InputFileError(f"{path}: line 1, column 1: nested too deeply to be a results.json") from None
    problem = _results_problem(results)
    if problem:
        raise InputFileError(f"{path}: {problem}")
    return results


def read_batch(out: Path) -> tuple[dict, list[str], list[str]]:
    """``({name: results.json}, [names not graded], [why a results.json was left out])``
    of a batch folder."""
    graded, not_graded, unreadable = {}, [], []
    for folder in sorted(p for p in Path(out).iterdir() if p.is_dir() and not p.name.startswith(".")):
        if os.path.lexists(folder / "results.json"):
            try:
                graded[folder.name] = read_results(folder / "results.json")
            except InputFileError as error:
                unreadable.append(f"{error}; left out")
        elif os.path.lexists(folder / "not-graded.json"):
            not_graded.append(folder.name)
    return graded, not_graded, unreadable


def lost_submissions(out: Path, not_graded: list[str]) -> dict[str, str]:
    """``{name: why}`` of the not-graded submissions whose grading worker died twice."""
    lost = {}
    for name in not_graded:
        try:
            why = read_results(Path(out) / name / "not-graded.json")["extra_data"].get("worker_died")
        except InputFileError:
            continue
        if isinstance(why, str) and why:
            lost[name] = why
    return lost


def _why(output: str) -> str:
    """One line of what went wrong: a failed test's output is the case's note,
    then the feedback, then what the code printed; the feedback's last line."""
    kept = (output or "").split("\n--- printed output ---")[0]
    lines = [line for line in kept.splitlines() if line.strip()]
    return lines[-1][:160] if lines else ""


def not_written(results: dict) -> set[str]:
    """The functions a results.json says are still the released stub (not written yet)."""
    return set(results["extra_data"].get("not_written", []))


def summarise(graded: dict, not_graded: list[str]) -> dict:
    """The numbers the report prints (see the module's docstring). Per function,
    ``mean`` and ``full`` are over the ``written`` submissions that wrote it;
    ``not_written`` counts the others."""
    functions = {}
    for name in FUNCTION_NAMES:
        parts = [r["extra_data"]["by_function"].get(name, {}) for r in graded.values()]
        wrote = [r["extra_data"]["by_function"].get(name, {}) for r in graded.values()
                 if name not in not_written(r)]
        scores = [p.get("score", 0.0) for p in wrote]
        most = max([p.get("max_score", 0.0) for p in parts] or [0.0])
        functions[name] = {"mean": sum(scores) / len(scores) if scores else 0.0, "max": most,
                           "full": sum(1 for s in scores if most and s >= most - 1e-9),
                           "written": len(wrote), "not_written": len(parts) - len(wrote)}
    failures, why, budget = Counter(), {}, Counter()
    for results in graded.values():
        unwritten = not_written(results)
        for test in results.get("tests", []):
            if test["name"].split("/")[0] in unwritten:
                continue   # not a wrong answer: counted as not written in the table
            if test.get("status") == "failed":
                failures[test["name"]] += 1
                why.setdefault(test["name"], Counter())[_why(test.get("output", ""))] += 1
                if "CPU budget" in test.get("output", ""):
                    budget[test["name"]] += 1
    totals = [r["score"] for r in graded.values()]
    histogram = [0] * BINS
    for total in totals:
        histogram[min(int(total // (100 / BINS)), BINS - 1)] += 1
    return {"graded": len(graded), "not_graded": not_graded,
            "grader_failed": sorted(n for n, r in graded.items() if r["extra_data"].get("grader_failed")),
            "functions": functions, "histogram": histogram, "totals": totals,
            "most_failed": [(case, count, why[case].most_common(1)[0][0])
                            for case, count in failures.most_common(10)],
            "out_of_budget": sorted(budget.items())}


def report(numbers: dict, lost: dict[str, str] | None = None, late: list[str] | None = None) -> str:
    """The report printed; ``lost`` (``lost_submissions``) marks the not-graded ones whose
    grading worker died twice; ``late`` are the lines of ``late_lines`` (with --due)."""
    lost = lost or {}
    lines = [f"{numbers['graded']} graded, {len(numbers['not_graded'])} not graded (regrade: "
             f"{', '.join(numbers['not_graded']) or 'none'}), {len(numbers['grader_failed'])} failed "
             f"by the grader{': ' + ', '.join(numbers['grader_failed']) if numbers['grader_failed'] else ''}",
             *(f"  {name}: {why}" for name, why in sorted(lost.items())),
             f"scores below are automatic, out of 100; {written_text(written_max_score())}, not in this "
             "summary nor in lms.csv (see --help)",
             "", f"{'function':38s} {'mean':>6s} {'of':>4s}  {'full marks':12s}  not written"]
    for name, f in numbers["functions"].items():
        full = f"{f['full']} of {f['written']}"
        lines.append(f"{name:38s} {f['mean']:6.2f} {f['max']:4g}  {full:12s}  {f['not_written']}")
    lines += ["(mean and full marks: of those who wrote the function; not written: still the released "
              "stub, left out of the cases below)"]
    lines += ["", "failed most often:"]
    lines += [f"  {count:4d}  {case}: {why}" for case, count, why in numbers["most_failed"]] or ["  none"]
    if numbers["out_of_budget"]:
        lines += ["", "out of their CPU budget:"]
        lines += [f"  {count:4d}  {case}" for case, count in numbers["out_of_budget"]]
    if late:
        lines += ["", *late]
    lines += ["", "automatic scores (of 100):"]
    widest = max(numbers["histogram"] + [1])
    for k, count in enumerate(numbers["histogram"]):
        low = k * 100 // BINS
        label = f"{low:3d}-{low + 100 // BINS - (0 if k == BINS - 1 else 1):3d}"
        lines.append(f"  {label} {'#' * round(40 * count / widest):40s} {count}")
    return "\n".join(lines)


def draw_histogram(numbers: dict, path: Path):
    import matplotlib
    import matplotlib.ticker
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    figure, axes = plt.subplots(figsize=(7, 3.5))
    axes.hist(numbers["totals"], bins=BINS, range=(0, 100), color="#4878a8", edgecolor="white")
    axes.set_xlabel("automatic score (of 100)")
    axes.set_ylabel("submissions")
    axes.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))   # no 2.5 students
    axes.set_title(f"{numbers['graded']} submissions graded")
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)


def read_timestamp(path: Path) -> datetime:
    """nbgrader's ``timestamp.txt`` ("2026-12-20 22:00:00.5 UTC"; no zone: UTC) as an aware
    UTC time; raises InputFileError naming the file, line and column."""
    lines = read_text(path, MAX_TIMESTAMP_BYTES, "nbgrader's timestamp").splitlines()
    number = next((k for k, line in enumerate(lines, 1) if line.strip()), 1)   # the first line with text
    line = lines[number - 1] if lines else ""
    column = len(line) - len(line.lstrip()) + 1
    words = " ".join(line.split()[:2])   # date and time; what follows is the zone
    try:
        moment = datetime.fromisoformat(words)
    except ValueError:
        raise InputFileError(f"{path}: line {number}, column {column}: not a time ({words[:40]!r}; "
                             "nbgrader writes 'YYYY-MM-DD HH:MM:SS[.ffffff] [UTC]')") from None
    return moment.replace(tzinfo=timezone.utc) if moment.tzinfo is None else moment.astimezone(timezone.utc)


def submitted_at(source, problems: list[str] | None = None) -> datetime | None:
    """When nbgrader received the workbook: ``timestamp.txt`` in the submission's folder
    (``submitted/<student>/workbook/``) or in its ``workbook/`` folder
    (``submitted/<student>/``), as an aware UTC time; never another assignment's (the
    bonus's ``submitted/<student>/bonus/timestamp.txt`` is its own hand-in).
    None when there is none that can be read; why one could not is added to ``problems``."""
    if not source:
        return None
    folder = Path(source)
    found = [folder / "timestamp.txt", folder / ASSIGNMENT / "timestamp.txt"] if folder.is_dir() else []
    for path in found:
        if not os.path.lexists(path):
            continue
        try:
            return read_timestamp(path)
        except InputFileError as error:
            if problems is not None:
                problems.append(f"{error}; that submission is not penalised")
    return None


def late(when: datetime | None, due: datetime, penalty_percent: float) -> tuple[int, float]:
    """(days late, counting started days; fraction of the score kept). ``penalty_percent``
    must be in [0, 100]: a negative one would raise the score."""
    if not 0 <= penalty_percent <= 100:
        raise ValueError(f"penalty_percent: {penalty_percent} is not in [0, 100]")
    if when is None or when <= due:
        return 0, 1.0
    days = math.ceil((when - due).total_seconds() / 86400)
    return days, max(0.0, 1.0 - penalty_percent / 100 * days)


def _final(results: dict, due: datetime | None, penalty_percent: float,
           problems: list[str] | None = None) -> tuple[datetime | None, int, float]:
    """(when submitted, days late, the score after the late penalty)."""
    if not due:
        return None, 0, results["score"]
    when = submitted_at(results["extra_data"].get("source", ""), problems)
    days, kept = late(when, due, penalty_percent)
    return when, days, round(results["score"] * kept, 6)


def late_lines(graded: dict, due: datetime, penalty_percent: float,
               problems: list[str] | None = None) -> list[str]:
    """The report's lines on lateness: how many were late and their mean penalty, those
    without a time, then one line per late submission (days late, automatic score
    before and after the penalty)."""
    rows, unknown = [], []
    for name, results in graded.items():
        when = submitted_at(results["extra_data"].get("source", ""), problems)
        days, kept = late(when, due, penalty_percent)
        if when is None:
            unknown.append(name)
        elif days:
            score = results["score"]
            rows.append((name, when, days, 100 * (1 - kept), score, round(score * kept, 6)))
    lines = [f"late (due {due.astimezone(timezone.utc):%Y-%m-%d %H:%M} UTC, {penalty_percent:g} % of the "
             f"score per started day): {len(rows)} of {len(graded)} late"
             + (f", mean penalty {sum(r[3] for r in rows) / len(rows):.1f} % of their score" if rows else "")
             + (f"; no time (not penalised): {', '.join(unknown)}" if unknown else "")]
    if rows:
        width = max(len("submission"), *(len(row[0]) for row in rows))
        lines.append(f"  {'submission':{width}s}  {'submitted (UTC)':16s}  {'days late':>9s}  "
                     f"{'automatic':>9s}  {'after penalty':>13s}")
        for name, when, days, _, score, final in rows:
            lines.append(f"  {name:{width}s}  {when:%Y-%m-%d %H:%M}  {days:9d}  {score:9g}  {final:13g}")
    return lines


def lms_csv(graded: dict, due: datetime | None = None, penalty_percent: float = 0.0,
            problems: list[str] | None = None) -> str:
    """OUT/lms.csv: ``student,automatic_score,automatic_max_score`` (and the late columns
    with ``due``, ``final_automatic_score`` the score after the penalty)."""
    header = ["student", *AUTOMATIC_COLUMNS]
    rows = [header + (["submitted", "days_late", "late_penalty_percent", "final_automatic_score"]
                      if due else [])]
    for name, results in graded.items():
        row = [name, results["score"], results["max_score"]]
        if due:
            when = submitted_at(results["extra_data"].get("source", ""), problems)
            days, kept = late(when, due, penalty_percent)
            row += [when.isoformat() if when else "unknown (not penalised)", days,
                    round(100 * (1 - kept), 6), round(results["score"] * kept, 6)]
        rows.append(row)
    return csv_text(rows)


# ---- Canvas and Moodle ---------------------------------------------------------

ROSTER_COLUMNS = {   # what a roster must have for each platform (besides "student")
    "canvas": ("name", "canvas_id", "sis_user_id", "sis_login_id", "section"),
    "moodle": (),    # and one of MOODLE_IDENTIFIERS
}
REQUIRED_VALUES = {"canvas": ("name", "canvas_id"), "moodle": ()}
MOODLE_IDENTIFIERS = {"email": "Email address", "idnumber": "ID number", "username": "Username"}
CANVAS_HEADER = ["Student", "ID", "SIS User ID", "SIS Login ID", "Section"]


class RosterError(ValueError):
    """A roster that cannot be used: the message names the file, line and column."""


def read_roster(path: Path, lms: str) -> tuple[list[str], dict[str, dict[str, str]]]:
    """``(columns, {student: row})`` of a roster CSV for ``lms`` (see ``--help``).

    The roster is read as a regular file of at most MAX_ROSTER_BYTES; each of its
    fields may have at most MAX_FIELD_CHARACTERS. Raises RosterError naming the file,
    line and column of what is wrong."""
    try:
        text = read_text(path, MAX_ROSTER_BYTES, "the roster").removeprefix("\ufeff")
    except InputFileError as error:
        raise RosterError(str(error)) from None
    # The csv module refuses a field over 131,072 characters with an error that names no
    # place. The file is bounded already, so one field may be all of it while it is
    # parsed; fields are then measured here, with their line and column.
    previous = csv.field_size_limit(MAX_ROSTER_BYTES)
    try:
        return _parse_roster(path, text, lms)
    except csv.Error as error:
        raise RosterError(f"{path}: not CSV ({error})") from None
    finally:
        csv.field_size_limit(previous)


def _too_long(path: Path, where: str, column, value: str) -> RosterError:
    return RosterError(f"{path}: {where}, column {column!r}: {len(value)} characters, more than "
                       f"the {MAX_FIELD_CHARACTERS} a roster's field may have")


def _parse_roster(path: Path, text: str, lms: str) -> tuple[list[str], dict[str, dict[str, str]]]:
    reader = csv.DictReader(io.StringIO(text, newline=""))
    columns = [c.strip() for c in reader.fieldnames or []]
    for number, column in enumerate(columns, 1):
        if len(column) > MAX_FIELD_CHARACTERS:
            raise _too_long(path, "line 1", number, column)
    reader.fieldnames = columns
    wanted = ("student",) + ROSTER_COLUMNS[lms]
    missing = [c for c in wanted if c not in columns]
    if lms == "moodle" and not any(c in columns for c in MOODLE_IDENTIFIERS):
        missing.append(" or ".join(MOODLE_IDENTIFIERS))
    if missing:
        raise RosterError(f"{path}: line 1: no column {', '.join(repr(c) for c in missing)} "
                          f"(a {lms} roster needs {', '.join(wanted)}"
                          f"{', and one of ' + ', '.join(MOODLE_IDENTIFIERS) if lms == 'moodle' else ''}; "
                          f"found {', '.join(columns) or 'no header'})")
    identifier = next((c for c in MOODLE_IDENTIFIERS if c in columns), None) if lms == "moodle" else None
    required = ("student",) + REQUIRED_VALUES[lms] + ((identifier,) if identifier else ())
    rows, first_line, ended = {}, {}, reader.line_num
    for row in reader:
        line = reader.line_num
        # a quoted field may span lines (an unclosed quote: the rest of the file)
        where = f"line {line}" if line == ended + 1 else f"lines {ended + 1}-{line}"
        ended = line
        if None in row:
            raise RosterError(f"{path}: line {line}: more fields than the header's {len(columns)} columns")
        row = {k: (v or "").strip() for k, v in row.items()}
        for column, value in row.items():
            if len(value) > MAX_FIELD_CHARACTERS:
                raise _too_long(path, where, column, value)
        if not any(row.values()):
            continue
        for column in required:
            if not row[column]:
                raise RosterError(f"{path}: line {line}, column {column!r}: empty")
        student = row["student"]
        if student in rows:
            raise RosterError(f"{path}: line {line}, column 'student': {student!r} is already on "
                              f"line {first_line[student]}")
        rows[student], first_line[student] = row, line
    if not rows:
        raise RosterError(f"{path}: no students (only a header)")
    return columns, rows


def platform_csv(lms: str, graded: dict, roster: dict[str, dict[str, str]], assignment: str,
                 due: datetime | None = None, penalty_percent: float = 0.0,
                 problems: list[str] | None = None) -> str:
    """The grade import of ``lms`` ("canvas" or "moodle"): one row per roster student
    who has a graded submission, the score after any late penalty."""
    identifier = next((c for c in MOODLE_IDENTIFIERS if c in next(iter(roster.values()))), None)
    if lms == "canvas":
        rows = [CANVAS_HEADER + [assignment]]
    else:
        rows = [[MOODLE_IDENTIFIERS[identifier], assignment]]
    for student in sorted(roster):
        if student not in graded:
            continue
        row, final = roster[student], _final(graded[student], due, penalty_percent, problems)[2]
        if lms == "canvas":
            rows.append([row["name"], row["canvas_id"], row["sis_user_id"], row["sis_login_id"],
                         row["section"], final])
        else:
            rows.append([row[identifier], final])
    return csv_text(rows)


def _deadline(text: str) -> datetime:
    """--due: an ISO 8601 time, UTC where it has no offset."""
    try:
        moment = datetime.fromisoformat(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an ISO 8601 time (e.g. 2026-12-20T23:59+01:00, "
                                         "or 2026-12-20 23:59 for UTC)") from None
    return moment.replace(tzinfo=timezone.utc) if moment.tzinfo is None else moment


def _percent(text: str) -> float:
    """--late-penalty: a percentage in [0, 100] (a negative penalty would raise scores)."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0 <= value <= 100:
        raise argparse.ArgumentTypeError(f"{text!r} is not a percentage in [0, 100]")
    return value


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr (exit status 2), no usage."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def class_answers(graded: dict) -> tuple[dict[str, dict[str, str]], list[str]]:
    """``({submission: {function: answer code}}, [submissions whose source cannot be read])``."""
    answers, unread = {}, []
    for name, results in graded.items():
        source = results["extra_data"].get("source")
        try:
            if not source:
                raise SubmissionError("no source in results.json")
            answers[name] = similarity.answers_of(read_submission(source))
        except SubmissionError:
            unread.append(name)
    return answers, unread


EPILOG = """\
Canvas and Moodle (--lms, --roster ROSTER.csv)
  The grader knows a student by the name of the submission's folder (nbgrader's
  student id with --by-student); the platform knows them by its own ids. The
  TA writes the roster: a CSV file with a header and one row per student.
  --lms canvas  columns: student, name, canvas_id, sis_user_id, sis_login_id,
                section (name and canvas_id must not be empty). Copy them from
                Canvas's gradebook export (Student, ID, SIS User ID, SIS Login
                ID, Section). --assignment must be the gradebook's column for
                the assignment, "Name (id)", e.g. "Kinematics workbook (123456)":
                Canvas matches the column by it.
  --lms moodle  columns: student and one of email, idnumber, username. Moodle's
                "Import grades > CSV file" then maps "Identify user by" to that
                column (Email address, ID number or Username) and the column
                --assignment (default "workbook") to the grade item.
  The score exported is the automatic score out of 100 (after the late
  penalty with --due). Graded submissions not in the roster are listed and
  left out; roster students without a graded submission are left out (no
  grade is written for them).

Written questions
  They are graded by hand in nbgrader, never by the grader, so they are not in
  lms.csv nor in the platform files, whose score is the automatic one. Make
  them a grade item of their own and import them from nbgrader's gradebook:
  in the course folder,
    nbgrader export --exporter=autograder.grader.nbgrader_export.WorkbookExport
  writes grades.csv with automatic_score, automatic_max_score, written_score
  and written_max_score per student and assignment.

Lateness (--due)
  The time is nbgrader's timestamp.txt of the workbook assignment: in the
  submission's folder or its workbook/ folder (grade --by-student submitted:
  submitted/<student>/workbook/timestamp.txt), never the bonus's.
"""


def main(argv=None) -> int:
    parser = _Parser(prog="python -m autograder summary", description=__doc__, epilog=EPILOG,
                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out", metavar="OUT", type=Path, help="the --out folder of a grading run")
    parser.add_argument("--due", metavar="TIME", type=_deadline,
                        help="the deadline, ISO 8601 (e.g. 2026-12-20T23:59+01:00; UTC if no offset)")
    parser.add_argument("--late-penalty", metavar="PERCENT", type=_percent, default=10.0,
                        help="percent of the score taken per started day late, 0 to 100 (default 10; "
                             "with --due)")
    parser.add_argument("--lms", choices=("generic", "canvas", "moodle"), default="generic",
                        help="also write OUT/lms-canvas.csv or OUT/lms-moodle.csv (needs --roster); "
                             "OUT/lms.csv (generic) is always written")
    parser.add_argument("--roster", metavar="CSV", type=Path,
                        help="the TA's roster: grader's student name -> the platform's ids (see below)")
    parser.add_argument("--assignment", metavar="COLUMN", default="workbook",
                        help='the grade column\'s header (Canvas: "Name (id)" of the assignment)')
    parser.add_argument("--similar-from", metavar="SCORE", type=float, default=similarity.THRESHOLD,
                        help=f"list pairs whose answer to a function has a similarity of at least SCORE "
                             f"(0..1, default {similarity.THRESHOLD})")
    args = parser.parse_args(argv)
    if not args.out.is_dir():
        parser.error(f"{args.out}: no such folder")
    if args.lms != "generic" and not args.roster:
        parser.error(f"--lms {args.lms} needs --roster CSV (what the TA must fill in: see below the options)")
    if args.lms == "canvas" and not args.assignment.rstrip().endswith(")"):
        parser.error('--lms canvas: --assignment must be the Canvas column "Name (id)", e.g. "Workbook (123456)"')
    if not 0 < args.similar_from <= 1:
        parser.error(f"--similar-from: {args.similar_from} is not in (0, 1]")
    if args.roster and args.lms == "generic":
        parser.error("--roster is for --lms canvas or --lms moodle")
    roster = None
    if args.roster:
        try:
            _, roster = read_roster(args.roster, args.lms)
        except RosterError as error:
            print(f"error: {error}", file=sys.stderr)
            return 2
    graded, not_graded, unreadable = read_batch(args.out)
    for problem in unreadable:
        print(f"warning: {problem}", file=sys.stderr)
    if not graded and not not_graded:
        print(f"error: {args.out} holds no results.json that can be read", file=sys.stderr)
        return 2
    numbers = summarise(graded, not_graded)
    answers, unread = class_answers(graded)
    hints = similarity.similar_pairs(answers, threshold=args.similar_from)
    problems = []   # timestamps that cannot be read: each said once
    late = late_lines(graded, args.due, args.late_penalty, problems) if args.due else None
    print(report(numbers, lost_submissions(args.out, not_graded), late))
    if unreadable:
        print(f"{len(unreadable)} results.json left out: they cannot be read (the warnings say why)")
    print()
    print("\n".join(similarity.report_lines(hints, len(answers), unread, args.similar_from)))
    draw_histogram(numbers, args.out / "summary.png")
    write_atomically(args.out / "lms.csv", lms_csv(graded, args.due, args.late_penalty, problems))
    write_atomically(args.out / "similarity.csv", similarity.similarity_csv(hints))
    written = [args.out / "summary.png", args.out / "lms.csv", args.out / "similarity.csv"]
    if args.lms != "generic":
        written.append(args.out / f"lms-{args.lms}.csv")
        write_atomically(written[-1], platform_csv(args.lms, graded, roster, args.assignment,
                                                   args.due, args.late_penalty, problems))
        left_out = sorted(set(graded) - set(roster))
        if left_out:
            print(f"\nnot in the roster {args.roster}, left out of {written[-1].name}: {', '.join(left_out)}")
    for problem in dict.fromkeys(problems):
        print(f"warning: {problem}", file=sys.stderr)
    print(f"\nwrote {', '.join(str(p) for p in written)}")
    return 0
