"""Every benchmark in one run: one table, one JSON (``make bench``).

    python tests/benchmarks/run_all.py [--quick] [--only kinematics ik ...]

Imports each bench module's ``measure(quick)`` in turn (kinematics,
jacobians, ik, native_limits, peers, lecture, grading, sandbox_memory,
protocol, workbook, blank_autograde; ``bench_lecture`` only when it exists, with a
note when not), prints one table of their rows (group, case, value, unit, target,
met, note) and writes build/bench/bench.json with the machine's CPU
count, load average (before and after), numpy version and BLAS threads.
``--quick`` is a smoke run of a few seconds per module; its numbers mean
nothing. The timings are only as good as the machine is quiet: compare the
load average with the CPU count before trusting them.

A module that raises is reported as a failed row, the others still run,
and the exit status is 1. Missed targets do not change the exit status (they
are results, not errors); they are listed at the end.
"""
from __future__ import annotations

import argparse
import importlib
import inspect
import os
import sys
import time
import traceback
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parents[1])]

from bench_rows import KEYS, REPO, machine_info, row, table, write_json  # noqa: E402

MODULES = ("kinematics", "jacobians", "ik", "native_limits", "peers", "lecture", "grading",
           "sandbox_memory", "protocol", "workbook", "blank_autograde")


def run_one(name: str, quick: bool) -> tuple[list[dict], float, str | None]:
    """(rows, seconds, error) of ``bench_<name>.measure``; a missing bench_lecture is a note, not an error."""
    if not (HERE / f"bench_{name}.py").is_file():
        return [row(name, f"bench_{name}.py not found: skipped", None, "", note="not in this checkout")], 0.0, None
    start = time.perf_counter()
    try:
        measure = importlib.import_module(f"bench_{name}").measure
        if "quick" in inspect.signature(measure).parameters:
            rows = measure(quick=quick)
        else:
            rows = measure()
        missing = [k for r in rows for k in KEYS if k not in r]
        if missing:
            raise ValueError(f"bench_{name}.measure: rows miss the keys {sorted(set(missing))}")
        return rows, time.perf_counter() - start, None
    except Exception as error:  # noqa: BLE001 - one broken benchmark must not hide the others
        traceback.print_exc()
        message = f"{type(error).__name__}: {error}"
        return ([row(name, "benchmark failed", None, "", note=message)], time.perf_counter() - start, message)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a smoke run (seconds; numbers mean nothing)")
    parser.add_argument("--only", nargs="+", choices=MODULES, metavar="NAME",
                        help=f"run only these of {', '.join(MODULES)}")
    parser.add_argument("--out", type=Path, default=None,
                        help="JSON file to write (default build/bench/bench.json)")
    args = parser.parse_args(argv)
    before = machine_info()
    print(f"{before['cpus']} CPUs, load average {before['load_average'][0]:.2f} (1 min), "
          f"numpy {before['numpy']}, BLAS {before['blas_threads']}"
          + (" -- quick smoke run, numbers mean nothing" if args.quick else ""), flush=True)
    rows, seconds, errors = [], {}, {}
    for name in args.only or MODULES:
        print(f"running bench_{name} ...", flush=True)
        module_rows, seconds[name], error = run_one(name, args.quick)
        rows += module_rows
        if error:
            errors[name] = error
    after = machine_info()
    print()
    print(table(rows))
    with_target = [r for r in rows if r["met"] is not None]
    missed = [r for r in with_target if not r["met"]]
    print(f"\ntargets met: {len(with_target) - len(missed)} of {len(with_target)}"
          + "".join(f"\n  missed: {r['group']}: {r['case']} = {r['value']} {r['unit']} (target {r['target']})"
                    for r in missed))
    print(f"load average {before['load_average'][0]:.2f} before, {after['load_average'][0]:.2f} after,"
          f" on {after['cpus']} CPUs; {sum(seconds.values()):.0f} s in all")
    extra = {"quick": args.quick, "load_average_after": after["load_average"], "seconds": seconds,
             "errors": errors}
    if args.out is None:
        path = write_json("bench.json", rows, **extra)
    else:
        import json
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps({"machine": before, **extra, "rows": rows}, indent=1) + "\n")
        path = args.out
    print(f"wrote {path.relative_to(REPO) if path.is_relative_to(REPO) else path}")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
