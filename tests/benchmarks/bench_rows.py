"""What every benchmark module shares: the row format, timing, the table and the JSON.

A row is a dict

    {"group": str, "case": str, "value": float | None, "unit": str,
     "target": str | None, "met": bool | None, ...}

``target`` says what the value should be ("<= 5 ms"), ``met`` whether it is
(None when the row has no target); extra keys (e.g. "note", "iterations")
are kept in the JSON. A value that could not be measured is None with a note.
"""
from __future__ import annotations

import ctypes
import glob
import json
import math
import os
import platform
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
OUT = REPO / "build" / "bench"
KEYS = ("group", "case", "value", "unit", "target", "met")


def row(group: str, case: str, value, unit: str, target: str | None = None, met: bool | None = None,
        **extra) -> dict:
    """One benchmark row (see the module docstring)."""
    value = None if value is None else float(value)
    return {"group": group, "case": case, "value": value, "unit": unit, "target": target,
            "met": None if met is None else bool(met), **extra}


def best_seconds(function, repeat: int, warm_up: bool = True) -> float:
    """Least wall time of ``repeat`` calls of ``function()``, after one warm-up call if ``warm_up``.

    The least is the run the other work on the machine disturbed least.
    """
    if warm_up:
        function()
    best = math.inf
    for _ in range(max(1, repeat)):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


def blas_threads() -> str:
    """numpy's BLAS and its thread count (asked of the OpenBLAS numpy ships, else from the env)."""
    blas = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
    name = f"{blas.get('name')} {blas.get('version')}"
    library = glob.glob(os.path.join(os.path.dirname(np.__file__) + ".libs", "libscipy_openblas*.so"))
    if library:
        try:
            return f"{name}, {ctypes.CDLL(library[0]).scipy_openblas_get_num_threads64_()} threads"
        except (OSError, AttributeError):
            pass
    return f"{name}, OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}"


def machine_info() -> dict:
    """CPU count, load average, Python, numpy and BLAS threads: what the timings depend on."""
    return {"cpus": os.cpu_count(), "load_average": list(os.getloadavg()),
            "python": platform.python_version(), "numpy": np.__version__,
            "blas_threads": blas_threads(), "machine": platform.machine()}


def format_value(value, unit: str) -> str:
    if value is None:
        return "-"
    if unit in ("iterations", "bones", "count") and float(value).is_integer():
        return f"{int(value)}"
    magnitude = abs(value)
    if magnitude != 0 and (magnitude >= 1e5 or magnitude < 1e-3):
        return f"{value:.3g}"
    return f"{value:.4g}"


def table(rows: list[dict]) -> str:
    """The rows as one plain-text table: group, case, value, unit, target, met, note."""
    cells = [("group", "case", "value", "unit", "target", "met", "note")]
    for r in rows:
        met = "" if r["met"] is None else ("yes" if r["met"] else "NO")
        cells.append((r["group"], r["case"], format_value(r["value"], r["unit"]), r["unit"],
                      r["target"] or "", met, r.get("note") or ""))
    widths = [max(len(c[k]) for c in cells) for k in range(len(cells[0]))]
    lines = []
    for number, c in enumerate(cells):
        lines.append("  ".join(text.rjust(w) if k == 2 else text.ljust(w)
                               for k, (text, w) in enumerate(zip(c, widths))).rstrip())
        if number == 0:
            lines.append("  ".join("-" * w for w in widths))
    return "\n".join(lines)


def write_json(name: str, rows: list[dict], **extra) -> Path:
    """Write ``build/bench/<name>`` with the machine info and the rows; returns the path."""
    OUT.mkdir(parents=True, exist_ok=True)
    path = OUT / name
    path.write_text(json.dumps({"machine": machine_info(), **extra, "rows": rows}, indent=1) + "\n")
    return path


def run_module(name: str, measure, quick: bool = False) -> list[dict]:
    """A bench module's ``__main__``: measure, print the table, write build/bench/<name>.json."""
    load = os.getloadavg()[0]
    started = time.perf_counter()
    rows = measure(quick=quick)
    info = machine_info()
    print(f"{info['cpus']} CPUs, numpy {info['numpy']}, BLAS {info['blas_threads']},"
          f" load average {load:.2f} at the start")
    print(table(rows))
    path = write_json(f"{name}.json", rows, seconds=time.perf_counter() - started)
    print(f"({time.perf_counter() - started:.0f} s; wrote {path.relative_to(REPO)})")
    return rows
