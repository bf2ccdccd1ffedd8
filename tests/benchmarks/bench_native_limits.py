"""Benchmark: how fast a long compiled IK solve stops (Ctrl-C, time limit).

Run with ``python tests/benchmarks/bench_native_limits.py [--quick]`` (about
ten seconds). Prints a table and writes build/bench/native_limits.json.
The rig is the one of the attack (issue 24, D9): 400 random bones and 2,000
effectors (bones repeat), where one Levenberg-Marquardt iteration takes
seconds. Rows (format in bench_rows.py):

1. Ctrl-C: a child process starts the solve (``time_limit=None``); once it
   has computed for 0.3 s of CPU (so it is inside ik_solve.c), SIGINT; the
   time from the signal to the child's ``except KeyboardInterrupt``
   (CLOCK_MONOTONIC on both sides), median and largest of 5 (target: the
   median <= 100 ms). ik_solve polls about every millisecond of work and
   notices the signal within a few ms; most of the rest is free() handing
   the 136 MB workspace back to the OS (20-70 ms on a 2-core VM);
2. the time limit: ``solve(..., time_limit=0.5)`` returns after how long
   (target <= 0.6 s).
The checks' overhead on the usual rigs needs two builds side by side: docs/security.md.
"""
import argparse
import os
import signal
import subprocess
import sys
import textwrap
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path[:0] = [str(HERE), str(REPO)]

from autograder.lab.native import NativeIK, library  # noqa: E402
from bench_rows import row, run_module  # noqa: E402
from kinlib.random_skeleton import random_skeleton  # noqa: E402

BONES, EFFECTORS = 400, 2000
INTERRUPT_TARGET_MS = 100.0
TIME_LIMIT_S = 0.5
CHILD = textwrap.dedent(f"""
    import sys, time, numpy as np
    from autograder.lab.native import NativeIK
    from kinlib.random_skeleton import random_skeleton
    rng = np.random.default_rng(0)
    solver = NativeIK(random_skeleton(rng, {BONES}), rng.integers(0, {BONES}, {EFFECTORS}))
    targets = rng.normal(size=({EFFECTORS}, 3))
    print("started", flush=True)
    try:
        solver.solve(targets, iterations=100, time_limit=None)
    except KeyboardInterrupt:
        print("interrupted", time.monotonic(), flush=True)
    """)


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def interrupt_ms() -> float:
    """Milliseconds from SIGINT to KeyboardInterrupt in a child busy in the compiled solve."""
    child = subprocess.Popen([sys.executable, "-c", CHILD], cwd=REPO, stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "started"
        since = cpu_seconds(child.pid)
        while cpu_seconds(child.pid) < since + 0.3:
            time.sleep(0.005)
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        out, _ = child.communicate(timeout=120)
    finally:
        if child.poll() is None:
            child.kill()
    return 1e3 * (float(out.split("interrupted")[1].split()[0]) - sent)


def measure(quick: bool = False) -> list[dict]:
    """The rows (``quick``: one interrupt, a 0.2 s time limit)."""
    if library.load() is None:
        return [row("native limits", "compiled IK", None, "", note=f"not compiled: {library.why_not()}")]
    group = f"native limits ({BONES} bones, {EFFECTORS} effectors)"
    times = sorted(interrupt_ms() for _ in range(1 if quick else 5))
    median = times[len(times) // 2]
    rows = [row(group, f"Ctrl-C to KeyboardInterrupt, median of {len(times)}", median, "ms",
                f"<= {INTERRUPT_TARGET_MS:g} ms", median <= INTERRUPT_TARGET_MS,
                note=f"largest {times[-1]:.1f} ms", all_ms=times)]
    rng = np.random.default_rng(0)
    solver = NativeIK(random_skeleton(rng, BONES), rng.integers(0, BONES, EFFECTORS))
    limit = 0.2 if quick else TIME_LIMIT_S
    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        run = solver.solve(rng.normal(size=(EFFECTORS, 3)), iterations=100, time_limit=limit)
    seconds = time.perf_counter() - start
    rows.append(row(group, f"solve with time_limit={limit:g} s returned after", seconds, "s",
                    f"<= {limit + 0.1:g} s", seconds <= limit + 0.1,
                    note=f"stopped by {run.stopped_by or 'nothing'}, {run.iterations} iterations"))
    return rows


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a smoke run")
    run_module("native_limits", measure, parser.parse_args().quick)
