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
graded submission, for a learning platform's grade import). With ``--due``
and ``--late-penalty`` it adds when each was submitted (nbgrader's
``timestamp.txt`` in the submission's folder), the days late (started days)
and the score after the penalty (a percentage of the score per day, at most
all of it); a submission without a time is not penalised and says so.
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

from .batch import write_atomically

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
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    figure, axes = plt.subplots(figsize=(7, 3.5))
    axes.hist(numbers["totals"], bins=BINS, range=(0, 100), color="#4878a8", edgecolor="white")
    axes.set_xlabel("total score (of 100)")
    axes.set_ylabel("submissions")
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


def _aware(text: str) -> datetime:
    moment = datetime.fromisoformat(text)
    return moment.replace(tzinfo=timezone.utc) if moment.tzinfo is None else moment


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m autograder summary", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out", metavar="OUT", type=Path, help="the --out folder of a grading run")
    parser.add_argument("--due", metavar="TIME", type=_aware,
                        help="the deadline, ISO 8601 (e.g. 2026-12-20T23:59+01:00; UTC if no offset)")
    parser.add_argument("--late-penalty", metavar="PERCENT", type=float, default=10.0,
                        help="percent of the score taken per started day late (default 10; with --due)")
    args = parser.parse_args(argv)
    if not args.out.is_dir():
        parser.error(f"{args.out}: no such folder")
    graded, not_graded = read_batch(args.out)
    if not graded and not not_graded:
        print(f"error: {args.out} holds no results.json", file=sys.stderr)
        return 2
    numbers = summarise(graded, not_graded)
    print(report(numbers))
    draw_histogram(numbers, args.out / "summary.png")
    write_atomically(args.out / "lms.csv", lms_csv(graded, args.due, args.late_penalty))
    print(f"\nwrote {args.out / 'summary.png'} and {args.out / 'lms.csv'}")
    return 0
