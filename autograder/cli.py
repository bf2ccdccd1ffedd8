"""The TA's command line: ``python -m autograder grade SUBMISSION... --out DIR``."""
from __future__ import annotations

import argparse
import csv
import json
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from kinlib.assignment import FUNCTION_NAMES

from .cases import BONUS_POINTS, DEFAULT_SEED, POINTS, all_cases, bonus_cases

DESCRIPTION = """\
Grade kinematics-workbook submissions with the reference cases.

A SUBMISSION is a .py file, a notebook (.ipynb) or a folder of them; the ten
functions are found by their names. Each function is graded on its own, with
the reference standing in for the other nine, in a sandboxed child process
(bubblewrap when installed, resource limits always).

The two bonus functions of notebook 08 are graded too and scored apart:
the "bonus" column (out of the bonus points), never part of the 100.

Writes DIR/<name>/results.json (Gradescope's format) for each submission and
DIR/grades.csv for the batch, and prints a table. Exits 0 whenever grading
ran, whatever the scores; 2 for bad arguments.
"""


def _names(paths: list[Path]) -> list[str]:
    names, seen = [], {}
    for path in paths:
        name = path.stem if path.is_file() else path.name
        seen[name] = seen.get(name, 0) + 1
        names.append(name if seen[name] == 1 else f"{name}-{seen[name]}")
    return names


def _grade_one(path: str, seed: int) -> dict:
    from .grade import grade_submission
    return grade_submission(path, seed=seed).gradescope()


def _progress(done: int, total: int, name: str):
    width = 30
    filled = width * done // total
    sys.stderr.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} {name[:40]:40s}")
    if done == total:
        sys.stderr.write("\n")
    sys.stderr.flush()


def _table(rows: list[tuple[str, dict]]) -> str:
    short = {name: name.split("_")[0][:5] for name in FUNCTION_NAMES}
    header = (f"{'submission':24s} " + " ".join(f"{short[n]:>5s}" for n in FUNCTION_NAMES)
              + "  total  bonus")
    lines = [header, "-" * len(header)]
    for name, results in rows:
        by_function = results["extra_data"]["by_function"]
        cells = " ".join(f"{by_function[n]['score']:5.1f}" for n in FUNCTION_NAMES)
        lines.append(f"{name[:24]:24s} {cells}  {results['score']:5.1f}  {_bonus(results):5.1f}")
    lines.append("columns: " + ", ".join(f"{short[n]} = {n} /{POINTS[n]}" for n in FUNCTION_NAMES)
                 + f"; bonus = {' + '.join(BONUS_POINTS)} /{sum(BONUS_POINTS.values())}, not in the total")
    return "\n".join(lines)


def _bonus(results: dict) -> float:
    return results["extra_data"].get("bonus", {}).get("score", 0.0)


def grade(args) -> int:
    paths = [Path(p) for p in args.submissions]
    missing = [str(p) for p in paths if not p.exists()]
    if missing:
        print(f"error: no such submission: {', '.join(missing)}", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    names = _names(paths)
    results = {}
    if args.workers > 1 and len(paths) > 1:
        with ProcessPoolExecutor(max_workers=args.workers) as pool:
            futures = {pool.submit(_grade_one, str(p), args.seed): n for p, n in zip(paths, names)}
            for done, future in enumerate(as_completed(futures), 1):
                results[futures[future]] = future.result()
                if not args.quiet:
                    _progress(done, len(paths), futures[future])
    else:
        for done, (path, name) in enumerate(zip(paths, names), 1):
            results[name] = _grade_one(str(path), args.seed)
            if not args.quiet:
                _progress(done, len(paths), name)
    for name in names:
        folder = out / name
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "results.json").write_text(json.dumps(results[name], indent=1) + "\n")
    with open(out / "grades.csv", "w", newline="") as file:
        writer = csv.writer(file)
        writer.writerow(["submission", "score", "max_score", *FUNCTION_NAMES, "bonus"])
        for name, path in zip(names, paths):
            r = results[name]
            writer.writerow([name, r["score"], r["max_score"],
                             *(r["extra_data"]["by_function"][n]["score"] for n in FUNCTION_NAMES),
                             _bonus(r)])
    if not args.quiet:
        print(_table([(name, results[name]) for name in names]))
        print(f"wrote {out / 'grades.csv'} and {len(names)} results.json")
    return 0


def list_cases(args) -> int:
    for function, cases in all_cases(args.seed).items():
        print(f"{function} ({POINTS[function]} points)")
        for case in cases:
            print(f"  {case.points:5.2f}  {case.id.split('/', 1)[1]:40s} {case.note}")
    for function, cases in bonus_cases(args.seed).items():
        print(f"{function} (BONUS, {BONUS_POINTS[function]} points apart from the 100)")
        for case in cases:
            print(f"  {case.points:5.2f}  {case.id.split('/', 1)[1]:40s} {case.note}")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m autograder", description=DESCRIPTION,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    grade_parser = commands.add_parser(
        "grade", help="grade submissions", description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    grade_parser.add_argument("submissions", nargs="+", metavar="SUBMISSION",
                              help=".py file, .ipynb notebook, or folder of them")
    grade_parser.add_argument("--out", required=True, metavar="DIR",
                              help="folder for <name>/results.json and grades.csv")
    grade_parser.add_argument("--workers", type=int, default=1, metavar="N",
                              help="submissions graded in parallel (default 1)")
    grade_parser.add_argument("--seed", type=int, default=DEFAULT_SEED,
                              help=f"seed of the randomized cases (default {DEFAULT_SEED})")
    grade_parser.add_argument("--quiet", action="store_true", help="no progress bar or table")
    grade_parser.set_defaults(run=grade)
    cases_parser = commands.add_parser("cases", help="list the cases and their points")
    cases_parser.add_argument("--seed", type=int, default=DEFAULT_SEED)
    cases_parser.set_defaults(run=list_cases)
    args = parser.parse_args(argv)
    if getattr(args, "workers", 1) < 1:
        parser.error("--workers must be at least 1")
    return args.run(args)
