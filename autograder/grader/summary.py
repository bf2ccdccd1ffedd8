"""A class at a glance: ``python -m autograder summary OUT``.

Reads every ``OUT/<name>/results.json`` (and ``not-graded.json``) a batch
wrote and prints:

* how many submissions were graded, not graded (the machine was too busy)
  and failed by the grader;
* per function: the mean score and how many got full marks;
* the cases failed most often, each with the most common first line of
  its feedback (what went wrong, in one line);
* cases that ran out of their CPU budget;
* a histogram of the totals (also drawn to ``OUT/summary.png``).

It also writes ``OUT/lms.csv`` (``student,score,max_score``: one row per
graded submission, for a learning platform's grade import) and, with
``--lms canvas`` or ``--lms moodle`` and a ``--roster``, the same scores in
that platform's import format (``OUT/lms-canvas.csv``, ``OUT/lms-moodle.csv``;
see ``--help`` for what the roster holds). With ``--due``
and ``--late-penalty`` it adds when each was submitted (nbgrader's
``timestamp.txt`` in the submission's folder), the days late (started days)
and the score after the penalty (a percentage of the score per day, at most
all of it); a submission without a time is not penalised and says so.

Similar answers (``OUT/similarity.csv`` and a section of the report) are
hints for a human to read, never a verdict and never scored: each pair of
submissions whose answer to some function is much alike after variable
names, literals, comments and the released stub are taken out
(autograder/grader/similarity.py says how). The answers are read again from the
submission each results.json names (``extra_data.source``); one whose source
is gone is listed as not compared.

Nothing here changes results.json or grades.csv.
"""
from __future__ import annotations

import argparse
import csv
import io
import json
import math
import sys
from collections import Counter
from datetime import datetime, timezone
from pathlib import Path

from kinlib.assignment import FUNCTION_NAMES

from . import similarity
from .batch import write_atomically
from .submission import SubmissionError, read_submission

BINS = 10   # histogram bins of 10 points


def read_batch(out: Path) -> tuple[dict, list[str]]:
    """``({name: results.json}, [names not graded])`` of a batch folder."""
    graded, not_graded = {}, []
    for folder in sorted(p for p in Path(out).iterdir() if p.is_dir() and not p.name.startswith(".")):
        if (folder / "results.json").is_file():
            try:
                graded[folder.name] = json.loads((folder / "results.json").read_text())
            except ValueError:
                continue
        elif (folder / "not-graded.json").is_file():
            not_graded.append(folder.name)
    return graded, not_graded


def _why(output: str) -> str:
    """One line of what went wrong: a failed test's output is the case's note,
    then the feedback, then what the code printed; the feedback's last line."""
    kept = (output or "").split("\n--- printed output ---")[0]
    lines = [line for line in kept.splitlines() if line.strip()]
    return lines[-1][:160] if lines else ""


def summarise(graded: dict, not_graded: list[str]) -> dict:
    """The numbers the report prints (see the module's docstring)."""
    functions = {}
    for name in FUNCTION_NAMES:
        parts = [r["extra_data"]["by_function"].get(name, {}) for r in graded.values()]
        scores = [p.get("score", 0.0) for p in parts]
        most = max([p.get("max_score", 0.0) for p in parts] or [0.0])
        functions[name] = {"mean": sum(scores) / len(scores) if scores else 0.0, "max": most,
                           "full": sum(1 for s in scores if most and s >= most - 1e-9)}
    failures, why, budget = Counter(), {}, Counter()
    for results in graded.values():
        for test in results.get("tests", []):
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


def report(numbers: dict) -> str:
    lines = [f"{numbers['graded']} graded, {len(numbers['not_graded'])} not graded (regrade: "
             f"{', '.join(numbers['not_graded']) or 'none'}), {len(numbers['grader_failed'])} failed "
             f"by the grader{': ' + ', '.join(numbers['grader_failed']) if numbers['grader_failed'] else ''}",
             "", f"{'function':38s} {'mean':>6s} {'of':>4s}  full marks"]
    for name, f in numbers["functions"].items():
        lines.append(f"{name:38s} {f['mean']:6.2f} {f['max']:4g}  {f['full']} of {numbers['graded']}")
    lines += ["", "failed most often:"]
    lines += [f"  {count:4d}  {case}: {why}" for case, count, why in numbers["most_failed"]] or ["  none"]
    if numbers["out_of_budget"]:
        lines += ["", "out of their CPU budget:"]
        lines += [f"  {count:4d}  {case}" for case, count in numbers["out_of_budget"]]
    lines += ["", "totals:"]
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
    axes.set_xlabel("total score (of 100)")
    axes.set_ylabel("submissions")
    axes.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))   # no 2.5 students
    axes.set_title(f"{numbers['graded']} submissions graded")
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)


def submitted_at(source) -> datetime | None:
    """When nbgrader received the submission: ``timestamp.txt`` in its folder or one
    below (``submitted/<student>/<assignment>/timestamp.txt``), as an aware UTC time."""
    folder = Path(source)
    found = [folder / "timestamp.txt"] + sorted(folder.glob("*/timestamp.txt")) if folder.is_dir() else []
    for path in found:
        try:
            text = path.read_text().strip()
            moment = datetime.fromisoformat(" ".join(text.split()[:2]))
        except (OSError, ValueError):
            continue
        return moment.replace(tzinfo=timezone.utc) if moment.tzinfo is None else moment.astimezone(timezone.utc)
    return None


def late(when: datetime | None, due: datetime, penalty_percent: float) -> tuple[int, float]:
    """(days late, counting started days; fraction of the score kept)."""
    if when is None or when <= due:
        return 0, 1.0
    days = math.ceil((when - due).total_seconds() / 86400)
    return days, max(0.0, 1.0 - penalty_percent / 100 * days)


def _final(results: dict, due: datetime | None, penalty_percent: float) -> tuple[datetime | None, int, float]:
    """(when submitted, days late, the score after the late penalty)."""
    if not due:
        return None, 0, results["score"]
    when = submitted_at(results["extra_data"].get("source", ""))
    days, kept = late(when, due, penalty_percent)
    return when, days, round(results["score"] * kept, 6)


def lms_csv(graded: dict, due: datetime | None = None, penalty_percent: float = 0.0) -> str:
    text = io.StringIO()
    writer = csv.writer(text)
    header = ["student", "score", "max_score"]
    writer.writerow(header + (["submitted", "days_late", "late_penalty_percent", "final_score"] if due else []))
    for name, results in graded.items():
        row = [name, results["score"], results["max_score"]]
        if due:
            when = submitted_at(results["extra_data"].get("source", ""))
            days, kept = late(when, due, penalty_percent)
            row += [when.isoformat() if when else "unknown (not penalised)", days,
                    round(100 * (1 - kept), 6), round(results["score"] * kept, 6)]
        writer.writerow(row)
    return text.getvalue()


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
    """``(columns, {student: row})`` of a roster CSV for ``lms`` (see ``--help``)."""
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as error:
        raise RosterError(f"{path}: cannot read the roster ({type(error).__name__}: {error})") from None
    reader = csv.DictReader(io.StringIO(text))
    columns = [c.strip() for c in reader.fieldnames or []]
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
    rows, first_line = {}, {}
    for row in reader:
        line = reader.line_num
        if None in row:
            raise RosterError(f"{path}: line {line}: more fields than the header's {len(columns)} columns")
        row = {k: (v or "").strip() for k, v in row.items()}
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
                 due: datetime | None = None, penalty_percent: float = 0.0) -> str:
    """The grade import of ``lms`` ("canvas" or "moodle"): one row per roster student
    who has a graded submission, the score after any late penalty."""
    text = io.StringIO()
    writer = csv.writer(text)
    identifier = next((c for c in MOODLE_IDENTIFIERS if c in next(iter(roster.values()))), None)
    if lms == "canvas":
        writer.writerow(CANVAS_HEADER + [assignment])
    else:
        writer.writerow([MOODLE_IDENTIFIERS[identifier], assignment])
    for student in sorted(roster):
        if student not in graded:
            continue
        row, final = roster[student], _final(graded[student], due, penalty_percent)[2]
        if lms == "canvas":
            writer.writerow([row["name"], row["canvas_id"], row["sis_user_id"], row["sis_login_id"],
                             row["section"], final])
        else:
            writer.writerow([row[identifier], final])
    return text.getvalue()


def _aware(text: str) -> datetime:
    moment = datetime.fromisoformat(text)
    return moment.replace(tzinfo=timezone.utc) if moment.tzinfo is None else moment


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
  The score exported is the total out of 100 (after the late penalty with
  --due). Graded submissions not in the roster are listed and left out;
  roster students without a graded submission are left out (no grade is
  written for them).
"""


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m autograder summary", description=__doc__, epilog=EPILOG,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out", metavar="OUT", type=Path, help="the --out folder of a grading run")
    parser.add_argument("--due", metavar="TIME", type=_aware,
                        help="the deadline, ISO 8601 (e.g. 2026-12-20T23:59+01:00; UTC if no offset)")
    parser.add_argument("--late-penalty", metavar="PERCENT", type=float, default=10.0,
                        help="percent of the score taken per started day late (default 10; with --due)")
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
    graded, not_graded = read_batch(args.out)
    if not graded and not not_graded:
        print(f"error: {args.out} holds no results.json", file=sys.stderr)
        return 2
    numbers = summarise(graded, not_graded)
    answers, unread = class_answers(graded)
    hints = similarity.similar_pairs(answers, threshold=args.similar_from)
    print(report(numbers))
    print()
    print("\n".join(similarity.report_lines(hints, len(answers), unread, args.similar_from)))
    draw_histogram(numbers, args.out / "summary.png")
    write_atomically(args.out / "lms.csv", lms_csv(graded, args.due, args.late_penalty))
    write_atomically(args.out / "similarity.csv", similarity.similarity_csv(hints))
    written = [args.out / "summary.png", args.out / "lms.csv", args.out / "similarity.csv"]
    if args.lms != "generic":
        written.append(args.out / f"lms-{args.lms}.csv")
        write_atomically(written[-1], platform_csv(args.lms, graded, roster, args.assignment,
                                                   args.due, args.late_penalty))
        left_out = sorted(set(graded) - set(roster))
        if left_out:
            print(f"\nnot in the roster {args.roster}, left out of {written[-1].name}: {', '.join(left_out)}")
    print(f"\nwrote {', '.join(str(p) for p in written)}")
    return 0
