"""Benchmark: what ``nbgrader autograde`` costs on a blank submission (the release untouched).

Run with ``python tests/benchmarks/bench_blank_autograde.py [--quick]`` (about
4 minutes on a quiet 2-core machine; ``make bench`` runs it with the others).
Prints a table and writes build/bench/blank_autograde.json: the wall and CPU
time of ``nbgrader autograde`` on a course made as tests/distribute/test_release.py
makes one, its "checksum" log lines (target 0), and each notebook's CPU split
into kernel start-up, demo and set-up cells, and the hidden test cells.
Target (issue 25): an unwritten function's test cell costs at most 1 s of CPU.
``--quick`` skips nbgrader and measures only each unwritten function's
``nbgrader_checks.points`` in a fresh process, as a kernel calls it.
Design notes: docs/internals.md, section tests/benchmarks/bench_blank_autograde.py.
"""
from __future__ import annotations

import json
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
sys.path[:0] = [str(HERE), str(REPO)]

from bench_rows import row, run_module  # noqa: E402

TARGET_S = 1.0   # CPU of one unwritten function's test cell
COURSE = "kinematics-workbook"
PROBE = "import os as _o; print('@@CPU', sum(_o.times()[:4]))"

# One process, as a kernel: each assignment function still the released stub, then its test cell's call.
IN_A_FRESH_PROCESS = """
import inspect, json, os, sys, tempfile
from kinlib import assignment
from kinlib.assignment import FUNCTION_NAMES
cpu = lambda: sum(os.times()[:4])
seconds = {}
for name in FUNCTION_NAMES:
    path = os.path.join(tempfile.mkdtemp(), name + ".py")   # a kernel keeps each cell's source
    with open(path, "w") as file:
        file.write(f"def {name}{inspect.signature(getattr(assignment, name))}:\\n    raise NotImplementedError()\\n")
    namespace = {}
    exec(compile(open(path).read(), path, "exec"), namespace)
    start = cpu()
    import importlib
    importlib.import_module("autograder.grader.nbgrader_checks").points(name, namespace[name], show=False)
    seconds[name] = cpu() - start
print(json.dumps(seconds))
"""


def _environment(root: Path) -> dict:
    from autograder.distribute.nbgrader_course import course_environment
    env = course_environment(root)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def autograde_blank(root: Path) -> dict:
    """Make the course, hand in the release untouched, autograde it: wall and CPU seconds."""
    from autograder.distribute.nbgrader_course import run_nbgrader, write_course_config
    env = _environment(root)
    write_course_config(root, COURSE, timeout=600)
    shutil.copytree(REPO / "notebooks" / "source", root / "source" / "workbook")
    run_nbgrader(["generate_assignment", "workbook"], root, env)
    shutil.copytree(root / "release" / "workbook", root / "submitted" / "blank" / "workbook")
    cpu, start = _children_cpu(), time.perf_counter()
    done = run_nbgrader(["autograde", "workbook"], root, env, timeout=3600)
    log = (done.stdout + done.stderr).splitlines()
    return {"wall": time.perf_counter() - start, "cpu": _children_cpu() - cpu,
            "checksum_warnings": sum("checksum" in line.lower() for line in log)}


def cells_cpu(notebook_path: Path, env: dict) -> dict:
    """One autograded notebook run again in a fresh kernel: ``{"start": CPU at the first
    cell, "tests": {function: CPU}, "other": CPU of the other cells}``."""
    import nbformat
    from nbclient import NotebookClient
    notebook = nbformat.read(notebook_path, as_version=4)
    code = [cell for cell in notebook.cells if cell.cell_type == "code"]
    cells = []
    for cell in code:
        cell.outputs = []
        cells += [nbformat.v4.new_code_cell(PROBE), cell]
    notebook.cells = cells + [nbformat.v4.new_code_cell(PROBE)]
    NotebookClient(notebook, timeout=600, kernel_name="python3", allow_errors=True,
                   resources={"metadata": {"path": str(notebook_path.parent)}}).execute(
        env=dict(env, NBGRADER_EXECUTION="autograde"))
    stamps = [float(next(o["text"] for o in cell.outputs if "@@CPU" in o.get("text", "")).split()[1])
              for cell in notebook.cells if cell.source == PROBE]
    tests, other = {}, 0.0
    for k, cell in enumerate(code):
        grade_id = cell.metadata.get("nbgrader", {}).get("grade_id", "")
        if grade_id.startswith("tests-"):
            tests[grade_id[len("tests-"):]] = stamps[k + 1] - stamps[k]
        else:
            other += stamps[k + 1] - stamps[k]
    return {"start": stamps[0], "tests": tests, "other": other}


def fresh_process_seconds() -> dict:
    done = subprocess.run([sys.executable, "-c", IN_A_FRESH_PROCESS], cwd=REPO, capture_output=True,
                          text=True, timeout=600, check=True)
    return json.loads(done.stdout.splitlines()[-1])


def measure(quick: bool = False) -> list[dict]:
    group = "blank autograde"
    fresh = fresh_process_seconds()
    worst = max(fresh, key=fresh.get)
    rows = [row(group, "unwritten function's points() in a fresh process (largest of 10)", fresh[worst], "s",
                f"<= {TARGET_S:g} s CPU", fresh[worst] <= TARGET_S,
                note=f"{worst}; the grader's import included in the first", seconds=fresh)]
    if quick:
        return rows
    with tempfile.TemporaryDirectory(prefix="bench-blank-") as folder:
        root = Path(folder) / "course"
        root.mkdir()
        total = autograde_blank(root)
        rows.append(row(group, "nbgrader autograde of a blank submission: wall", total["wall"], "s",
                        note=f"load average {os.getloadavg()[0]:.1f}"))
        rows.append(row(group, "nbgrader autograde of a blank submission: CPU (nbgrader + kernels)",
                        total["cpu"], "s"))
        rows.append(row(group, "nbgrader autograde of a blank submission: 'checksum' warnings",
                        total["checksum_warnings"], "lines", "0", total["checksum_warnings"] == 0,
                        note="one per test cell while the release stripped a hidden part"))
        env = _environment(root)
        notebooks = sorted((root / "autograded" / "blank" / "workbook").glob("*.ipynb"))
        parts = {path.stem: cells_cpu(path, env) for path in notebooks}
    tests = {name: cpu for part in parts.values() for name, cpu in part["tests"].items()}
    starts = [part["start"] for part in parts.values()]
    worst = max(tests, key=tests.get)
    rows += [
        row(group, f"kernel start-up, CPU per notebook (mean of {len(starts)})", sum(starts) / len(starts), "s"),
        row(group, "demo, set-up and check cells, CPU (all notebooks)",
            sum(part["other"] for part in parts.values()), "s"),
        row(group, f"the {len(tests)} unwritten functions' test cells, CPU in all", sum(tests.values()), "s"),
        row(group, "an unwritten function's test cell, CPU (largest)", tests[worst], "s",
            f"<= {TARGET_S:g} s", tests[worst] <= TARGET_S,
            note=f"{worst}; the first test cell of a notebook imports the grader", seconds=tests),
    ]
    return rows


if __name__ == "__main__":
    import argparse
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="no nbgrader: points() in a fresh process")
    run_module("blank_autograde", measure, parser.parse_args().quick)
