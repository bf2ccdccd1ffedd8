"""Benchmark: grading time of one submission and throughput with 1 and 2 workers.

Run with ``python tests/benchmarks/bench_grading.py [--submissions N] [--quick]``
(about 3 minutes; ``make bench`` runs it with the others). Prints a table
and writes build/bench/grading.json. Each submission is the reference
solution written out as a student's .py file (tests/reference_submission.py),
graded through the CLI (``python -m autograder grade ... --workers W``), so
the times include starting the CLI and every sandboxed child.

Rows: one submission end to end (target <= 10 s); for 1 and 2 workers, a
batch of N (default 24) submissions in submissions per minute, and the time
for 200 extrapolated from it (target: 200 in < 10 min with 2 workers). The
extrapolation is linear in the batch's time, start-up included, so it errs
on the slow side.
"""
import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path[:0] = [str(HERE), str(REPO / "tests"), str(REPO)]

from bench_rows import row, run_module  # noqa: E402
from reference_submission import write_reference_submission  # noqa: E402

from autograder.grader.runner import sandbox_mode  # noqa: E402

SUBMISSIONS = 24
ONE_TARGET_S = 10.0
CLASS_SIZE = 200
CLASS_TARGET_MIN = 10.0
WORKERS = (1, 2)


def grade_batch(paths, workers, out):
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "autograder", "grade", *map(str, paths), "--out", str(out),
                    "--workers", str(workers), "--quiet"], cwd=REPO, check=True)
    return time.perf_counter() - start


def measure(quick: bool = False, submissions: int = SUBMISSIONS) -> list[dict]:
    """All rows of this benchmark (``quick``: batches of 2 submissions)."""
    submissions = 2 if quick else submissions
    sandbox = sandbox_mode()
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        paths = [write_reference_submission(folder / f"student{k:03d}.py") for k in range(submissions)]
        one = grade_batch(paths[:1], 1, folder / "one")
        rows.append(row("grading", "one submission end to end (CLI start-up included)", one, "s",
                        f"<= {ONE_TARGET_S:g} s", one <= ONE_TARGET_S, note=f"sandbox: {sandbox}"))
        for workers in WORKERS:
            seconds = grade_batch(paths, workers, folder / f"w{workers}")
            per_minute = 60 * submissions / seconds
            rows.append(row("grading", f"{workers} worker(s): throughput", per_minute, "per min",
                            note=f"{submissions} graded in {seconds:.1f} s", workers=workers,
                            submissions=submissions, seconds=seconds))
            minutes = CLASS_SIZE / per_minute
            target = met = None
            if workers == 2:
                target, met = f"< {CLASS_TARGET_MIN:g} min", minutes < CLASS_TARGET_MIN
            rows.append(row("grading", f"{workers} worker(s): {CLASS_SIZE} submissions", minutes, "min",
                            target, met, note=f"extrapolated from {submissions}", workers=workers))
    return rows


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--submissions", type=int, default=SUBMISSIONS)
    parser.add_argument("--quick", action="store_true", help="a smoke run (2 submissions)")
    args = parser.parse_args()
    run_module("grading", lambda quick: measure(quick, args.submissions), args.quick)
