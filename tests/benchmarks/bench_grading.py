"""Benchmark: grading time of one submission and throughput of a batch.

Run with ``make bench`` (or ``python tests/benchmarks/bench_grading.py
[--submissions N]``). Prints a table and writes build/bench/grading.json.
Targets (issue: the grader): one submission end to end in <= 10 s.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path[:0] = [str(REPO / "tests"), str(REPO)]

from reference_submission import write_reference_submission  # noqa: E402

from autograder.runner import sandbox_mode  # noqa: E402


def grade_batch(paths, workers, out):
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "autograder", "grade", *map(str, paths), "--out", str(out),
                    "--workers", str(workers), "--quiet"], cwd=REPO, check=True)
    return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--submissions", type=int, default=50)
    parser.add_argument("--out", type=Path, default=REPO / "build" / "bench")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        paths = [write_reference_submission(folder / f"student{k:03d}.py") for k in range(args.submissions)]
        one = grade_batch(paths[:1], 1, folder / "one")
        rows = {"sandbox": sandbox_mode(), "cpus": os.cpu_count(), "one_submission_s": one,
                "target_one_submission_s": 10.0}
        for workers in (1, 2):
            seconds = grade_batch(paths, workers, folder / f"w{workers}")
            rows[f"batch_{workers}_workers_s"] = seconds
            rows[f"per_minute_{workers}_workers"] = 60 * len(paths) / seconds
    rows["submissions"] = args.submissions
    print(f"sandbox {rows['sandbox']}, {rows['cpus']} CPUs")
    print(f"one submission end to end (CLI, incl. start-up): {one:6.2f} s  (target <= 10 s)")
    for workers in (1, 2):
        print(f"{args.submissions} submissions, {workers} worker(s): {rows[f'batch_{workers}_workers_s']:6.1f} s"
              f" = {rows[f'per_minute_{workers}_workers']:5.1f} per minute")
    (args.out / "grading.json").write_text(json.dumps(rows, indent=1) + "\n")
    return 0 if one <= 10 else 1


if __name__ == "__main__":
    sys.exit(main())
