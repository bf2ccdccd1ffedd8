"""The TA's command line: ``python -m autograder grade SUBMISSION... --out DIR``."""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from kinlib.assignment import FUNCTION_NAMES

from . import runner, sandbox_check, summary
from .batch import BatchLock, grader_version, output_names, submission_digest, write_atomically
from .cases import BONUS_POINTS, DEFAULT_SEED, POINTS, all_cases, bonus_cases
from .spreadsheet import csv_text
from .submission import FELL_BACK
from .workers import Task, grade_in_workers
from .written import AUTOMATIC_COLUMNS, WRITTEN_COLUMNS, written_max_score, written_text

DESCRIPTION = """\
Grade kinematics-workbook submissions with the reference cases.

A SUBMISSION is a .py file, a notebook (.ipynb) or a folder of them; the
assignment functions are found by their names. Each function is graded on its own, with
the reference standing in for the functions it builds on (never for one that
would answer for it), in a sandboxed child process
(bubblewrap, plus resource limits). Where bubblewrap is missing or cannot
make its sandbox here, nothing is graded (exit 5, with the reason and the
fix) unless you ask for --unsandboxed (or KIN_SANDBOX=limits-only): resource
limits only, and the table, each results.json and Gradescope's output say so.

The score is the automatic part of the grade: the assignment functions, 100
points (the "auto" column; automatic_score in grades.csv). The workbook's
written questions are graded by hand in nbgrader, never here: the table,
grades.csv (written_max_score, an empty written_score) and each results.json
name them apart, with their points summed from the notebooks' question cells
(autograder/grader/written.py).

The bonus functions of notebook 08 are graded too and scored apart:
the "bonus" column (out of the bonus points), never part of the 100.

Time limits are CPU budgets measured on this machine (a multiple of the
reference's CPU time per case, plus a floor), so a busy machine does not cost
points. The reference's times are kept in $XDG_CACHE_HOME/kinematics-workbook/
budgets and measured again when the grader, the cases, the CPU, Python or
numpy change (--recalibrate: measure them again now); each results.json says
which were used (extra_data.budgets: measured now, or cached and when). A case stopped by the wall-clock hang guard with
CPU budget left is run again; a submission that still could not be graded
gets no score: DIR/<name>/not-graded.json says which cases, its grades.csv
row says "not graded", and DIR/regrade.txt lists it for --regrade.

Each submission is graded in a worker process of its own (--workers at
once). A worker that dies (kill -9, the OOM killer) loses only the
submission it was grading, which is graded once more in a fresh worker; one
whose worker dies twice is not graded ("the grading worker died twice
(signal N)" in its not-graded.json and the table, "not graded" in
grades.csv, listed in DIR/regrade.txt), the batch goes on, and the run
exits 4.

Each submission's folder DIR/<name>/ is named after its path relative to
the batch's common folder (letters, digits, _ and -; -2, -3 ... where two
would clash); with --by-student DIR each child of DIR is one submission
named by it. Each submission's results.json (Gradescope's format) is written
as soon as it is graded, and DIR/grades.csv (one row per folder in DIR, with
the source path) after each one, atomically: a killed run keeps what it
graded and --resume goes on from there; grading some submissions again
updates their rows and keeps the others. One grader at a time per DIR.
Whatever goes wrong with one submission stays in its results.json.

Exit status:
  0  every submission was graded, whatever the scores
  2  bad arguments, or a DIR another grader holds
  3  some were not graded: the machine was too busy (regrade them with
     --regrade DIR/regrade.txt)
  4  the grader itself failed: on some submissions (score 0, the error in
     their results.json), on a submission whose grading worker died twice
     (not graded), or before grading any (the reference would not run in
     the sandbox: the message gives the child's error)
  5  no sandbox: bubblewrap is missing or refused here and --unsandboxed
     was not given; nothing was graded
"""

NOT_GRADED = 3   # exit status: some submissions could not be graded (the machine was too busy)
FAILED = 4       # exit status: the grader itself failed (on some submissions, or on the reference)
NO_SANDBOX = 5   # exit status: no working sandbox and no --unsandboxed: nothing graded
RESULTS, NOT_GRADED_FILE = "results.json", "not-graded.json"
# A submission whose worker died workers.ATTEMPTS (2) times. Its exit status is FAILED,
# not NOT_GRADED: 3 says "the machine was busy, just regrade later", but a worker
# killed twice on the same submission is the grader failing on it (its own work for
# that submission ran out of memory, or something kills it): someone must look first.
LOST = "not graded: the grading worker died twice"


def _grade_one(path: str, seed: int, budgets: dict | None = None) -> dict:
    """results.json of one submission; whatever goes wrong stays in it (score 0, why).
    Its content's digest is taken first, so that it names what was graded."""
    digest = submission_digest(Path(path))
    try:
        from .grade import grade_submission
        results = grade_submission(path, seed=seed, budgets=budgets).gradescope()
        results["extra_data"]["submission_sha256"] = digest
        fell_back = _fell_back(Path(path))
        if fell_back:
            results["extra_data"][FELL_BACK_KEY] = fell_back
        return results
    except Exception as error:  # noqa: BLE001 - one submission must not end the batch
        return {"score": 0.0, "max_score": float(sum(POINTS.values())), "tests": [],
                "visibility": "visible",
                "output": f"the grader failed on this submission ({type(error).__name__}: "
                          f"{str(error)[:500]}); tell the course staff",
                "extra_data": {"by_function": {n: {"score": 0.0, "max_score": float(POINTS[n])}
                                               for n in FUNCTION_NAMES},
                               "grader_failed": f"{type(error).__name__}: {str(error)[:500]}",
                               "submission_sha256": digest}}


FELL_BACK_KEY = "answers_from_my_answers"   # results.json extra_data: {"unreadable": [...], "functions": [...]}


def _fell_back(path: Path) -> dict | None:
    """``{"unreadable": notebooks, "functions": names}`` where a folder's notebook could not be
    read and my-answers/ stood in for its functions (submission.py's rule); else None."""
    from .submission import SubmissionError, read_submission
    if not path.is_dir():
        return None
    try:
        source = read_submission(path)
    except SubmissionError:
        return None
    return ({"unreadable": source.unreadable, "functions": source.from_my_answers}
            if source.fell_back else None)


def _lost(how: str) -> dict:
    """The result of a submission whose grading worker died twice (``how`` the last one
    ended: "signal 9"): no score, saved as not-graded.json like a too-busy one."""
    why = f"{LOST} ({how})"
    return {"score": 0.0, "max_score": float(sum(POINTS.values())), "tests": [], "visibility": "visible",
            "output": f"{why} — killed from outside, or out of memory, while grading this submission; "
                      "this is not a score",
            "extra_data": {"by_function": {n: {"score": 0.0, "max_score": float(POINTS[n])}
                                           for n in FUNCTION_NAMES},
                           "not_graded": ["all cases"], "worker_died": why}}


def _not_graded(results: dict) -> list[str]:
    return results["extra_data"].get("not_graded", [])


def _worker_died(results: dict) -> str:
    """Why a lost submission was not graded ("" for any other)."""
    return results["extra_data"].get("worker_died", "")


def _progress(done: int, total: int, name: str, started: float):
    width = 30
    filled = width * done // total
    elapsed = time.monotonic() - started
    left = elapsed / done * (total - done) if done else 0.0
    sys.stderr.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} "
                     f"{_clock(elapsed)} elapsed, {_clock(left)} left  {name[:30]:30s}")
    if done == total:
        sys.stderr.write("\n")
    sys.stderr.flush()


def _clock(seconds: float) -> str:
    minutes, seconds = divmod(int(round(seconds)), 60)
    return f"{minutes // 60}:{minutes % 60:02d}:{seconds:02d}" if minutes >= 60 else f"{minutes}:{seconds:02d}"


def _table(rows: list[tuple[str, dict]]) -> str:
    short = {name: name.split("_")[0][:5] for name in FUNCTION_NAMES}
    header = (f"{'submission':24s} " + " ".join(f"{short[n]:>5s}" for n in FUNCTION_NAMES)
              + "   auto  bonus")
    lines = [header, "-" * len(header)]
    for name, results in rows:
        if _not_graded(results):   # no score to show: say why
            lines.append(f"{name[:24]:24s} {_worker_died(results) or runner.BUSY}")
            continue
        by_function = results["extra_data"]["by_function"]
        cells = " ".join(f"{by_function[n]['score']:5.1f}" for n in FUNCTION_NAMES)
        mark = f"  {FELL_BACK}" if results["extra_data"].get(FELL_BACK_KEY) else ""
        lines.append(f"{name[:24]:24s} {cells}  {results['score']:5.1f}  {_bonus(results):5.1f}{mark}")
    lines.append("columns: " + ", ".join(f"{short[n]} = {n} /{POINTS[n]}" for n in FUNCTION_NAMES)
                 + f"; auto = the automatic score /{sum(POINTS.values())}"
                 + f"; bonus = {' + '.join(BONUS_POINTS)} /{sum(BONUS_POINTS.values())}, not in the total (auto)")
    lines.append(f"{written_text(written_max_score())}, not in this table")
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


def _students(folder: Path) -> list[Path]:
    """One submission per child of ``folder`` (nbgrader's ``submitted/<student>/`` too)."""
    return sorted(p for p in folder.iterdir() if not p.name.startswith(".")
                  and (p.is_dir() or p.suffix in (".py", ".ipynb")))


def _batch(args) -> tuple[list[str], list[Path]]:
    """The names and paths to grade; raises ValueError for bad arguments."""
    paths = [Path(p) for p in args.submissions]
    names = output_names(paths) if paths else []
    if args.by_student:
        folder = Path(args.by_student)
        if not folder.is_dir():
            raise ValueError(f"--by-student: {folder} is not a folder")
        students = _students(folder)
        paths += students
        names += output_names(students, by_student=True)
    if args.regrade:
        try:
            regrade = _regrade_list(Path(args.regrade))
        except OSError as error:
            raise ValueError(f"--regrade: {error}") from None
        names += [name for name, _ in regrade]
        paths += [path for _, path in regrade]
    if not paths:
        raise ValueError("no submissions (give SUBMISSION paths, --by-student DIR or --regrade FILE)")
    missing = [str(p) for p in paths if not p.exists()]
    if missing:
        raise ValueError(f"no such submission: {', '.join(missing)}")
    if len(set(names)) != len(names):
        raise ValueError("two submissions would share a name: " + ", ".join(
            sorted({n for n in names if names.count(n) > 1})))
    return names, paths


def _stamp(results: dict, name: str, path: Path, seed: int) -> dict:
    """What --resume compares: the grader's version (its cases with it), the seed, the
    source and the submission's content."""
    results["extra_data"].update(name=name, source=str(path.resolve()), seed=seed,
                                 grader_version=grader_version())
    results["extra_data"].setdefault("submission_sha256", submission_digest(path))
    return results


def _already_graded(folder: Path, path: Path, seed: int) -> dict | None:
    try:
        results = json.loads((folder / RESULTS).read_text())
        extra = results["extra_data"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    same = (extra.get("source") == str(path.resolve()) and extra.get("seed") == seed
            and extra.get("grader_version") == grader_version() and not extra.get("grader_failed")
            and extra.get("submission_sha256") == submission_digest(path)
            and extra.get("limits_only", False) == (runner.sandbox_mode() == "limits-only"))
    return results if same else None


def _save(out: Path, name: str, results: dict):
    """The submission's results, written atomically (the other file of the pair removed)."""
    graded = not _not_graded(results)
    folder = out / name
    write_atomically(folder / (RESULTS if graded else NOT_GRADED_FILE), json.dumps(results, indent=1) + "\n")
    (folder / (NOT_GRADED_FILE if graded else RESULTS)).unlink(missing_ok=True)


def grade(args) -> int:
    try:
        names, paths = _batch(args)
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    previous = os.environ.get(sandbox_check.VARIABLE)
    if args.unsandboxed:   # in the environment: the pool's workers grade the same way
        os.environ[sandbox_check.VARIABLE] = sandbox_check.LIMITS_ONLY
    try:
        return _grade_in_sandbox(args, names, paths)
    finally:   # main() may be called in-process (tests): leave the environment as it was
        if args.unsandboxed and previous is None:
            del os.environ[sandbox_check.VARIABLE]
        elif args.unsandboxed:
            os.environ[sandbox_check.VARIABLE] = previous


def _grade_in_sandbox(args, names: list[str], paths: list[Path]) -> int:
    """Refuse (NO_SANDBOX) without a working sandbox or the opt-in; else grade into --out."""
    try:
        mode = runner.sandbox_mode()
    except runner.SandboxUnavailable as error:
        print(f"error: nothing graded: {error}", file=sys.stderr)
        return NO_SANDBOX
    if mode == "limits-only":
        print(f"warning: {runner.sandbox_description()}", file=sys.stderr)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    try:
        with BatchLock(out):
            return _grade_batch(args, out, names, paths)
    except BlockingIOError:
        print(f"error: another grader is writing to {out}; wait for it, or use another --out",
              file=sys.stderr)
        return 2


def _grade_batch(args, out: Path, names: list[str], paths: list[Path]) -> int:
    results, todo = _resumed(args, out, names, paths)
    from .budgets import CalibrationError, budgets_for
    from kinlib.assignment import ALL_FUNCTION_NAMES
    budgets = None
    if todo:
        try:   # measured once, here, and shared by the workers
            budgets = budgets_for(ALL_FUNCTION_NAMES, args.seed,
                                  recalibrate=getattr(args, "recalibrate", False))
        except CalibrationError as error:
            if error.busy:
                print(f"error: not graded, the machine was too busy to measure the CPU budgets: "
                      f"{error}", file=sys.stderr)
                return NOT_GRADED
            print(f"error: the grader failed before grading anything: {error}", file=sys.stderr)
            return FAILED
    _grade_all(args, out, todo, results, budgets, args.workers)
    busy = [(name, path) for name, path in todo
            if _not_graded(results[name]) and not _worker_died(results[name])]
    _grade_all(args, out, busy, results, budgets, 1, progress=False)   # one at a time: the machine is quieter
    _write_csv(out)
    return _summarise(args, out, names, paths, results)


def _resumed(args, out: Path, names: list[str], paths: list[Path]):
    """``(results, todo)``: results kept by --resume, and the (name, path) pairs still to grade."""
    results, todo = {}, []
    for name, path in zip(names, paths):
        kept = _already_graded(out / name, path, args.seed) if args.resume else None
        if kept is not None:
            results[name] = kept
        else:
            todo.append((name, path))
    if args.resume and not args.quiet:
        print(f"--resume: {len(results)} already graded, {len(todo)} to grade", file=sys.stderr)
    return results, todo


def _grade_all(args, out: Path, todo: list, results: dict, budgets, workers: int, progress: bool = True):
    """Grade ``todo``, ``workers`` at once, each submission in a worker process of its own
    (autograder/grader/workers.py: a worker that dies loses only its submission, which is
    graded once more in a fresh one), saving each result and grades.csv as it comes."""
    started, paths, done = time.monotonic(), dict(todo), []

    def finished(task: Task, result: dict):
        done.append(task.name)
        results[task.name] = _stamp(result, task.name, paths[task.name], args.seed)
        _save(out, task.name, results[task.name])
        _write_csv(out)   # after every submission: a killed run keeps what it graded
        if progress and not args.quiet:
            _progress(len(done), len(todo), task.name, started)

    def died(task: Task, how: str):
        start = "" if args.quiet or not progress else "\n"   # below the progress bar
        print(f"{start}warning: the worker grading {task.name} died ({how}); grading it again in a "
              "fresh worker", file=sys.stderr)

    tasks = [Task(name, (str(path), args.seed, budgets)) for name, path in todo]
    grade_in_workers(tasks, _grade_one, workers, finished, lost=lambda task, how: finished(task, _lost(how)),
                     died=died)


def _summarise(args, out: Path, names: list[str], paths: list[Path], results: dict) -> int:
    """Write (or remove) regrade.txt, print the table and the failures; return the exit code."""
    not_graded = [(name, path) for name, path in zip(names, paths) if _not_graded(results[name])]
    failed = [name for name in names if results[name]["extra_data"].get("grader_failed")]
    lost = [name for name in names if _worker_died(results[name])]
    busy = [name for name, _ in not_graded if name not in lost]
    regrade_file = out / "regrade.txt"
    if not_graded:
        write_atomically(regrade_file, "".join(f"{name}\t{path.resolve()}\n" for name, path in not_graded))
    else:
        regrade_file.unlink(missing_ok=True)
    if not args.quiet:
        limits_only = [n for n in names if results[n]["extra_data"].get("limits_only")]
        if limits_only:
            print(f"{sandbox_check.LIMITS_ONLY_NOTICE}: {len(limits_only)} of {len(names)} "
                  "submission(s) below ran with resource limits only, not in the sandbox")
        print(_table([(name, results[name]) for name in names]))
        print(f"wrote {out / 'grades.csv'} and {len(names) - len(not_graded)} results.json")
    if failed:
        print(f"{len(failed)} submission(s) the grader FAILED on (score 0, see their results.json): "
              f"{', '.join(failed)}", file=sys.stderr)
    if lost:
        print(f"{len(lost)} submission(s) LOST, not graded (the worker grading each died twice: killed "
              f"from outside, or out of memory — see dmesg; find why, then regrade): "
              f"{', '.join(f'{name} ({_worker_died(results[name])})' for name in lost)}", file=sys.stderr)
    if busy:
        print(f"{len(busy)} submission(s) NOT GRADED (the grading machine was too busy — "
              f"regrade): {', '.join(busy)}", file=sys.stderr)
    if not_graded:
        print(f"  python -m autograder grade --regrade {regrade_file} --out {out}", file=sys.stderr)
    return FAILED if failed or lost else NOT_GRADED if not_graded else 0


CSV_HEADER = ["submission", "source", *AUTOMATIC_COLUMNS, *FUNCTION_NAMES, "bonus", *WRITTEN_COLUMNS]


def _write_csv(out: Path):
    """grades.csv: one row per submission folder in ``out`` (this run's and earlier
    runs' alike, so a regrade or --resume of some submissions keeps the others), in
    name order, written atomically. ``automatic_score`` is the assignment functions' score;
    ``written_score`` stays empty (graded by hand in nbgrader, never here) beside
    ``written_max_score``, the written questions' points (empty where the notebooks
    that say them are not installed)."""
    written_max = written_max_score()
    written = ["", "" if written_max is None else written_max]
    rows = []
    for folder in sorted(p for p in out.iterdir() if p.is_dir() and not p.name.startswith(".")):
        for file_name in (RESULTS, NOT_GRADED_FILE):
            try:
                r = json.loads((folder / file_name).read_text())
                extra = r["extra_data"]
            except (OSError, ValueError, KeyError, TypeError):
                continue
            source = extra.get("source", "")
            if file_name == NOT_GRADED_FILE:
                rows.append([folder.name, source, "not graded", r["max_score"],
                             *([""] * len(FUNCTION_NAMES)), "", *written])
            else:
                rows.append([folder.name, source, r["score"], r["max_score"],
                             *(extra["by_function"][n]["score"] for n in FUNCTION_NAMES), _bonus(r),
                             *written])
            break
    write_atomically(out / "grades.csv", csv_text([CSV_HEADER, *rows]))   # no cell runs as a formula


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


def _course_elsewhere(argv) -> int:
    """``course`` is listed here for ``--help``, but it makes a course, which is
    ``autograder.distribute.course``'s, and the grader never imports
    ``autograder.distribute``: ``python -m autograder`` (``autograder/__main__.py``)
    sends it there before this CLI runs."""
    print("python -m autograder course: run it as `python -m autograder course ...` "
          "(autograder.distribute.course), not through autograder.grader.cli", file=sys.stderr)
    return 2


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
    grade_parser.add_argument("--by-student", metavar="DIR",
                              help="one submission per child of DIR, named by it (nbgrader's "
                                   "submitted/ folder: DIR/<student>/<assignment>/...)")
    grade_parser.add_argument("--resume", action="store_true",
                              help="skip submissions DIR already holds results of, graded by this "
                                   "grader version with this seed from the same content (a killed "
                                   "run goes on; an edited submission is graded again)")
    grade_parser.add_argument("--out", required=True, metavar="DIR",
                              help="folder for <name>/results.json and grades.csv")
    grade_parser.add_argument("--workers", type=int, default=1, metavar="N",
                              help="submissions graded in parallel (default 1)")
    grade_parser.add_argument("--seed", type=int, default=DEFAULT_SEED,
                              help=f"seed of the randomized cases (default {DEFAULT_SEED})")
    grade_parser.add_argument("--quiet", action="store_true", help="no progress bar or table")
    grade_parser.add_argument("--recalibrate", action="store_true",
                              help="measure the reference's CPU times (the budgets) again, "
                                   "not from the cache of earlier runs on this machine")
    grade_parser.add_argument("--unsandboxed", action="store_true",
                              help="grade even without a working bubblewrap, with resource limits "
                                   "only (as KIN_SANDBOX=limits-only; every output says so)")
    grade_parser.set_defaults(run=grade)
    summary_parser = commands.add_parser("summary", help="a class at a glance: means, "
                                         "most failed cases, a histogram (OUT/summary.png), OUT/lms.csv, "
                                         "similarity hints (summary --help)")
    summary_parser.add_argument("rest", nargs=argparse.REMAINDER, help="OUT [--due TIME --late-penalty PERCENT]")
    summary_parser.set_defaults(run=lambda args: summary.main(args.rest))
    course_parser = commands.add_parser("course", add_help=False,
                                        help="course init DIR: an nbgrader course for the workbook")
    course_parser.add_argument("rest", nargs=argparse.REMAINDER)
    course_parser.set_defaults(run=lambda args: _course_elsewhere(args.rest))
    cases_parser = commands.add_parser("cases", help="list the cases and their points")
    cases_parser.add_argument("--seed", type=int, default=DEFAULT_SEED)
    cases_parser.set_defaults(run=list_cases)
    argv = sys.argv[1:] if argv is None else list(argv)
    # summary and course parse all their options themselves (argparse's REMAINDER
    # misses a leading --help, so `course --help` would be refused here)
    if argv[:1] == ["summary"]:
        return summary.main(argv[1:])
    if argv[:1] == ["course"]:
        return _course_elsewhere(argv[1:])
    args = parser.parse_args(argv)
    if getattr(args, "workers", 1) < 1:
        parser.error("--workers must be at least 1")
    return args.run(args)
