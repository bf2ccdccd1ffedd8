"""Benchmark: grading time of one submission and of a class of 200 with 2 workers.

Run with ``python tests/benchmarks/bench_grading.py [--submissions N] [--quick]``
(about 10 minutes at today's speed; ``make bench`` runs it with the others).
Prints a table and writes build/bench/grading.json. Everything is graded
through the CLI (``python -m autograder grade ... --workers W``), so the
times include starting the CLI and every sandboxed child. The submissions are
the test corpus's (tests/submissions/), copied round-robin to make the class.

Rows, each with the load average before and after and the CPU seconds of the
CLI and all it started (``CpuCount``): one submission with the budgets
measured now and with cached budgets (target <= 5 s); the class with 2
workers (target: 200 in <= 3 min), every submission graded, none extrapolated.
The budgets' cache is a temporary folder here, warmed by the first row.

Design notes: docs/internals.md, section tests/benchmarks/bench_grading.py.
"""
import argparse
import os
import resource
import shutil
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
from submissions.build import submission_text  # noqa: E402

from autograder.grader.runner import sandbox_mode  # noqa: E402

CLASS_SIZE = 200
WORKERS = 2
ONE_TARGET_S = 5.0
CLASS_TARGET_S = 180.0
# a few real submissions, honest and buggy, copied round-robin to make the class
CORPUS = ("alternatives/fk_recursive_memo.py", "alternatives/jac_central_difference.py",
          "alternatives/lbs_einsum.py", "mutants/cr_off_by_one_segment.py",
          "mutants/copy_shallow_copy.py")


def write_class(folder: Path, size: int) -> list[Path]:
    """``size`` submissions: the reference and CORPUS's, copied in turn."""
    folder.mkdir(parents=True, exist_ok=True)
    originals = [write_reference_submission(folder / "original-reference.py").read_text()]
    originals += [submission_text(REPO / "tests" / "submissions" / name) for name in CORPUS]
    (folder / "original-reference.py").unlink()
    paths = []
    for k in range(size):
        path = folder / f"student{k:03d}.py"
        path.write_text(originals[k % len(originals)], encoding="utf-8")
        paths.append(path)
    return paths


def load() -> float:
    return os.getloadavg()[0]


CPUACCT = Path("/sys/fs/cgroup/cpuacct")   # cgroup v1's CPU accounting hierarchy


def children_cpu_seconds() -> float:
    """CPU seconds of this process's waited-for children and theirs: the CLI and its
    workers. Not the sandboxes: bubblewrap's pid 1 never lets the grader wait for the
    processes inside, so their CPU time is nobody's child's (``CpuCount``)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


class CpuCount:
    """CPU seconds of a command and everything it starts, sandboxes included.

    In a cgroup of its own of cgroup v1's cpuacct hierarchy where there is one
    (the grader moves its children into memory and pids cgroups, other
    hierarchies, so they stay in this one): its cpuacct.usage. Elsewhere the
    waited-for children's rusage, which misses the sandboxes' processes (about
    a third of the total): ``kind`` says which.
    """

    def __init__(self):
        self.folder = CPUACCT / f"kin-bench-{os.getpid()}"
        try:
            self.folder.mkdir()
            self.kind = "cgroup"
        except OSError:
            self.folder, self.kind = None, "rusage (sandboxes not counted)"
        self._start = children_cpu_seconds()

    def enter(self):
        """In the command's process, before it execs: join the cgroup."""
        if self.folder is not None:
            (self.folder / "cgroup.procs").write_text(str(os.getpid()))

    def seconds(self) -> float:
        if self.folder is not None:
            return int((self.folder / "cpuacct.usage").read_text()) / 1e9
        return children_cpu_seconds() - self._start

    def close(self):
        """Remove the cgroup once the last of the command's processes has gone."""
        for _ in range(50) if self.folder is not None else ():
            try:
                self.folder.rmdir()
                return
            except OSError:   # a process still exiting
                time.sleep(0.1)


def grade_batch(paths, workers: int, out: Path, cache: Path, recalibrate: bool = False):
    """(seconds, load before, load after, CPU seconds, how counted) of the CLI grading ``paths``."""
    env = dict(os.environ, XDG_CACHE_HOME=str(cache))
    before = load()
    count = CpuCount()
    start = time.perf_counter()
    try:
        subprocess.run([sys.executable, "-m", "autograder", "grade", *map(str, paths), "--out", str(out),
                        "--workers", str(workers), "--quiet", *(["--recalibrate"] if recalibrate else [])],
                       cwd=REPO, check=True, env=env, preexec_fn=count.enter)
        seconds = time.perf_counter() - start
        return seconds, before, load(), count.seconds(), count.kind
    finally:
        count.close()


def _load_note(before: float, after: float, cpu: float, counted: str) -> str:
    return f"load {before:.2f} -> {after:.2f} on {os.cpu_count()} CPUs; {cpu:.1f} CPU s ({counted})"


def measure(quick: bool = False, submissions: int = CLASS_SIZE) -> list[dict]:
    """All rows of this benchmark (``quick``: a class of 2)."""
    size = 2 if quick else submissions
    sandbox = sandbox_mode()
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        cache = folder / "cache"
        paths = write_class(folder / "class", size)
        for label, recalibrate in (("budgets measured now (empty cache)", True),
                                   ("budgets from the cache", False)):
            seconds, before, after, cpu, counted = grade_batch(paths[:1], 1, folder / "one", cache, recalibrate)
            shutil.rmtree(folder / "one")
            target = met = None
            if not recalibrate:
                target, met = f"<= {ONE_TARGET_S:g} s", seconds <= ONE_TARGET_S
            rows.append(row("grading", f"one submission end to end, {label}", seconds, "s", target, met,
                            note=f"{_load_note(before, after, cpu, counted)}; sandbox: {sandbox}",
                            load_before=before, load_after=after, cpu_seconds=cpu, cpu_counted=counted))
        seconds, before, after, cpu, counted = grade_batch(paths, WORKERS, folder / "class-out", cache)
        target = met = None
        if size == CLASS_SIZE:
            target, met = f"<= {CLASS_TARGET_S:g} s", seconds <= CLASS_TARGET_S
        rows.append(row("grading", f"{size} submissions, {WORKERS} workers", seconds, "s", target, met,
                        note=f"{_load_note(before, after, cpu, counted)}; budgets from the cache",
                        workers=WORKERS, submissions=size, load_before=before, load_after=after,
                        cpu_seconds=cpu, cpu_per_submission=cpu / size, cpu_counted=counted))
        rows.append(row("grading", f"{WORKERS} workers: throughput", 60 * size / seconds, "per min",
                        note=f"{size} graded in {seconds:.1f} s; {_load_note(before, after, cpu, counted)}",
                        workers=WORKERS, submissions=size))
    return rows


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--submissions", type=int, default=CLASS_SIZE)
    parser.add_argument("--quick", action="store_true", help="a smoke run (2 submissions)")
    args = parser.parse_args()
    run_module("grading", lambda quick: measure(quick, args.submissions), args.quick)
