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

Time limits are CPU budgets measured on this machine when grading starts
(a multiple of the reference's CPU time per case, plus a floor), so a busy
machine does not cost points. A case stopped by the wall-clock hang guard with
CPU budget left is run again; a submission that still could not be graded
gets no score: DIR/<name>/not-graded.json says which cases, its grades.csv
row says "not graded", and DIR/regrade.txt lists it for --regrade.

Writes DIR/<name>/results.json (Gradescope's format) for each submission and
DIR/grades.csv for the batch, and prints a table. Exits 0 whenever every
submission was graded, whatever the scores; 3 when some were not (the
machine was too busy: regrade them with --regrade DIR/regrade.txt, which
updates their rows in DIR/grades.csv); 2 for bad arguments.
"""

NOT_GRADED = 3   # exit status: some submissions could not be graded (the machine was too busy)


def _names(paths: list[Path]) -> list[str]:
    names, seen = [], {}
    for path in paths:
        name = path.stem if path.is_file() else path.name
        seen[name] = seen.get(name, 0) + 1
        names.append(name if seen[name] == 1 else f"{name}-{seen[name]}")
    return names


def _grade_one(path: str, seed: int, budgets: dict | None = None) -> dict:
    from .grade import grade_submission
    return grade_submission(path, seed=seed, budgets=budgets).gradescope()


def _not_graded(results: dict) -> list[str]:
    return results["extra_data"].get("not_graded", [])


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


def _regrade_list(path: Path) -> list[tuple[str, Path]]:
    """(name, submission) pairs of a regrade file: lines "name<TAB>path"."""
    pairs = []
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if line.strip():
            name, tab, submission = line.partition("\t")
            if not tab:
                raise ValueError(f"{path}: line {number}: expected NAME<TAB>PATH, got {line!r}")
            pairs.append((name, Path(submission)))
    return pairs


def grade(args) -> int:
    paths = [Path(p) for p in args.submissions]
    names = _names(paths)
    if args.regrade:
        try:
            regrade = _regrade_list(Path(args.regrade))
        except (OSError, ValueError) as error:
            print(f"error: --regrade: {error}", file=sys.stderr)
            return 2
        names += [name for name, _ in regrade]
        paths += [path for _, path in regrade]
    if not paths:
        print("error: no submissions (give SUBMISSION paths or --regrade FILE)", file=sys.stderr)
        return 2
    missing = [str(p) for p in paths if not p.exists()]
    if missing:
        print(f"error: no such submission: {', '.join(missing)}", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    from .budgets import CalibrationError, budgets_for
    from kinlib.assignment import ALL_FUNCTION_NAMES
    try:   # measured once, here, and shared by the workers
        budgets = budgets_for(ALL_FUNCTION_NAMES, args.seed)
    except CalibrationError as error:
        print(f"error: not graded, the CPU budgets could not be measured: {error}", file=sys.stderr)
        return NOT_GRADED
    results = {}
    if args.workers > 1 and len(paths) > 1:
        with ProcessPoolExecutor(max_workers=args.workers) as pool:
            futures = {pool.submit(_grade_one, str(p), args.seed, budgets): n
                       for p, n in zip(paths, names)}
            for done, future in enumerate(as_completed(futures), 1):
                results[futures[future]] = future.result()
                if not args.quiet:
                    _progress(done, len(paths), futures[future])
    else:
        for done, (path, name) in enumerate(zip(paths, names), 1):
            results[name] = _grade_one(str(path), args.seed, budgets)
            if not args.quiet:
                _progress(done, len(paths), name)
    for path, name in zip(paths, names):   # after the batch, one at a time: the machine is quieter
        if _not_graded(results[name]):
            results[name] = _grade_one(str(path), args.seed, budgets)
    not_graded = [(name, path) for path, name in zip(paths, names) if _not_graded(results[name])]
    for name in names:
        folder = out / name
        folder.mkdir(parents=True, exist_ok=True)
        graded = not _not_graded(results[name])
        (folder / ("results.json" if graded else "not-graded.json")).write_text(
            json.dumps(results[name], indent=1) + "\n")
        (folder / ("not-graded.json" if graded else "results.json")).unlink(missing_ok=True)
    _write_csv(out / "grades.csv", names, results, keep_others=bool(args.regrade))
    regrade_file = out / "regrade.txt"
    if not_graded:
        regrade_file.write_text("".join(f"{name}\t{path.resolve()}\n" for name, path in not_graded))
    else:
        regrade_file.unlink(missing_ok=True)
    if not args.quiet:
        print(_table([(name, results[name]) for name in names]))
        print(f"wrote {out / 'grades.csv'} and {len(names) - len(not_graded)} results.json")
    if not_graded:
        print(f"{len(not_graded)} submission(s) NOT GRADED (the grading machine was too busy — "
              f"regrade): {', '.join(name for name, _ in not_graded)}\n"
              f"  python -m autograder grade --regrade {regrade_file} --out {out}", file=sys.stderr)
        return NOT_GRADED
    return 0


def _write_csv(path: Path, names, results, keep_others: bool):
    """grades.csv: one row per submission; with ``keep_others`` the rows already
    there for other submissions stay (a regrade updates its own rows)."""
    header = ["submission", "score", "max_score", *FUNCTION_NAMES, "bonus"]
    rows = {}
    if keep_others and path.is_file():
        with open(path, newline="") as file:
            for row in csv.reader(file):
                if row and row != header:
                    rows[row[0]] = row
    for name in names:
        r = results[name]
        if _not_graded(r):
            rows[name] = [name, "not graded", r["max_score"], *([""] * len(FUNCTION_NAMES)), ""]
        else:
            rows[name] = [name, r["score"], r["max_score"],
                          *(r["extra_data"]["by_function"][n]["score"] for n in FUNCTION_NAMES),
                          _bonus(r)]
    with open(path, "w", newline="") as file:
        writer = csv.writer(file)
        writer.writerow(header)
        writer.writerows(rows.values())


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
    grade_parser.add_argument("submissions", nargs="*", metavar="SUBMISSION",
                              help=".py file, .ipynb notebook, or folder of them")
    grade_parser.add_argument("--regrade", metavar="FILE",
                              help="also grade the submissions listed in FILE (DIR/regrade.txt of a "
                                   "run that could not grade them), keeping their names")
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
