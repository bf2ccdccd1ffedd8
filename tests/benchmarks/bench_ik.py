"""Benchmark: inverse kinematics, every solver on every rig, and the drag-to-IK step.

Run with ``python tests/benchmarks/bench_ik.py [--quick]`` (a minute or
two; ``make bench`` runs it with the others). Prints a table and writes
build/bench/ik.json. Rows (format in bench_rows.py):

1. from rest to a reachable target, PGD, GN, LM (plain and compiled) and
   IPOPT on each rig: iterations and wall time until E < 1e-10;
2. the lamps: the best solver from rest to E < 1e-10 (target <= 5 ms);
3. the warm-start step on the hand: one target moved by 1 cm, five
   iterations (target <= 0.3 ms CPU with the compiled Levenberg-Marquardt).

Times are the least of a few repeats (PGD and IPOPT: one run); the warm
start's are this thread's CPU times (``time.thread_time``).
Design notes (targets, effectors, what is timed): docs/internals.md, section tests/benchmarks/bench_ik.py.
"""
import argparse
import re
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path[:0] = [str(HERE), str(REPO)]

import kinlib  # noqa: E402
from autograder.lab import native  # noqa: E402
from autograder import reference  # noqa: E402
from autograder.lab.compiled_ik import CompiledIKProblem  # noqa: E402
from autograder.course_data import course_data_path  # noqa: E402
from autograder.lab.exact_ik import ipopt  # noqa: E402
from autograder.lab.solvers import (IKProblem, gauss_newton, gradient_descent,  # noqa: E402
                                    levenberg_marquardt)
from bench_rows import row, run_module  # noqa: E402
from kinlib import children  # noqa: E402
from kinlib.random_skeleton import random_pose  # noqa: E402

COURSE_DATA = course_data_path()
COURSE_RIGS = ("robot-arm", "ikea-lamp", "chimpanzee-hand")
LAMPS = ("desk-lamp", "ikea-lamp")
SOLVED = 1e-10             # "reached": E below this
LAMP_TARGET_MS = 5.0
WARM_START_TARGET_MS = 0.3
WARM_START_ITERATIONS = 5
DRAG = 0.01                # 1 cm, the rigs being in metres
DRAG_SOLVER = "LM (compiled)"   # the target's solver: LM follows a drag (PGD hardly moves in 5 steps)


def rigs(quick):
    """(label, rig) for the bundled rigs and, when present, the course's rigs."""
    found = [(name, kinlib.bundled_rig(name)) for name in kinlib.BUNDLED_RIGS]
    if not quick and (COURSE_DATA / "robot-arm.json").is_file():
        found += [(f"course {name}", kinlib.read_rig(COURSE_DATA / f"{name}.json", weights="optional"))
                  for name in COURSE_RIGS]
    return found


def effectors(rig):
    """The rig's IK effectors: its ik_constraints, or its leaf bones when it has none."""
    if rig.ik_constraints.size:
        return rig.ik_constraints
    return np.array([j for j, below in enumerate(children(rig.skeleton)) if not below])


def reached(run):
    """(iterations, seconds) when E first fell below SOLVED, or None."""
    k = next((k for k, energy in enumerate(run.energies) if energy < SOLVED), None)
    return None if k is None else (k, run.seconds[k])


def descend_until_solved(problem, z0, max_iterations, max_seconds):
    """PGD in rounds of 50 iterations until E < SOLVED or a budget runs out; one Run."""
    run = gradient_descent(problem, 0, z0)
    while len(run.energies) - 1 < max_iterations and run.seconds[-1] < max_seconds:
        more = gradient_descent(problem, 50, run.angles)
        run.energies += more.energies[1:]
        run.seconds += [run.seconds[-1] + s for s in more.seconds[1:]]
        run.angles = more.angles
        if run.energy < SOLVED:
            break
    return run


def best_run(solve, repeat):
    """The run with the least time to E < SOLVED (or to its end) of ``repeat`` runs."""
    runs = [solve() for _ in range(repeat)]
    return min(runs, key=lambda run: (reached(run) or (0, run.seconds[-1]))[1])


def solver_rows(label, rig, quick, seed=0):
    rng = np.random.default_rng(seed)
    skeleton, b = rig.skeleton, effectors(rig)
    targets = reference.transformed_tips(reference.copy_skeleton_at(skeleton, random_pose(rng, skeleton)), b)
    rest = np.zeros(3 * len(skeleton))
    start = time.perf_counter()
    compiled = CompiledIKProblem(skeleton, b, targets)
    build = time.perf_counter() - start
    start = time.perf_counter()
    one_call = native.NativeIK(skeleton, b)
    prepare = time.perf_counter() - start
    plain = IKProblem(skeleton, b, targets)
    repeat = 1 if quick else 3
    iterations = 20 if quick else 200
    needed = {}        # iterations the compiled run took: the plain run takes the same steps (tested)

    def plain_run(solver, method):
        return lambda: method(plain, needed.get(solver, iterations), rest)

    solves = {
        "PGD (CasADi)": lambda: descend_until_solved(compiled, rest, 100 if quick else 20000,
                                                       1 if quick else 5),
        "GN (compiled)": lambda: one_call.solve(targets, rest, method="GN", iterations=iterations),
        "LM (compiled)": lambda: one_call.solve(targets, rest, method="LM", iterations=iterations),
        "GN (IKProblem)": plain_run("GN", gauss_newton),
        "LM (IKProblem)": plain_run("LM", levenberg_marquardt),
        "IPOPT": lambda: ipopt(plain, rest),
    }
    group = f"IK {label}"
    rows = [row(group, f"{label} ({len(skeleton)} bones, effectors {list(map(int, b))}):"
                       " CasADi build of the compiled problem (PGD's)", 1e3 * build, "ms"),
            row(group, f"{label}: NativeIK prepared (GN and LM compiled; the C library built once"
                       " before, cached)", 1e3 * prepare, "ms",
                note="compiled" if one_call.native else f"Python fallback: {native.library.why_not()}")]
    results = {}
    for solver, solve in solves.items():
        run = best_run(solve, 1 if solver.startswith(("PGD", "IPOPT")) else repeat)
        hit = reached(run)
        if hit is None:
            rows.append(row(group, f"{solver}: iterations to E < 1e-10", None, "iterations",
                            note=f"not reached: E = {run.energy:.3g} after {len(run.energies) - 1}"
                                 f" iterations, {run.seconds[-1]:.3f} s", final_energy=run.energy))
            continue
        k, seconds = hit
        needed[solver.split()[0]] = k
        counted = re.search(r"(\d+) iterations", run.solver)    # IPOPT reports its own iterations
        if solver == "IPOPT" and counted:
            k = int(counted.group(1))
        results[solver] = seconds
        rows.append(row(group, f"{solver}: iterations to E < 1e-10", k, "iterations"))
        rows.append(row(group, f"{solver}: wall time to E < 1e-10", 1e3 * seconds, "ms",
                        final_energy=run.energy))
    return rows, results


def warm_start_rows(quick):
    """The hand, solved, one target dragged 1 cm: five iterations of each solver."""
    scene = next(s for s in kinlib.ik_scenes() if s["name"] == "hand-reachable")
    rig = kinlib.bundled_rig("hand")
    solved = np.array(scene["optimum_angles"], dtype=float)
    targets = np.array(scene["targets"], dtype=float).reshape(-1, 3)
    casadi = CompiledIKProblem(rig.skeleton, scene["effectors"], targets)   # built once
    solver = native.prepared(rig.skeleton, scene["effectors"])             # prepared once
    rows = []
    cases = (("LM (compiled)", lambda moved: solver.solve(moved, solved, method="LM",
                                                         iterations=WARM_START_ITERATIONS), True),
             ("GN (compiled)", lambda moved: solver.solve(moved, solved, method="GN",
                                                         iterations=WARM_START_ITERATIONS), True),
             ("LM (CasADi)", lambda moved: levenberg_marquardt(casadi.moved_to(moved), WARM_START_ITERATIONS,
                                                               solved), True),
             ("PGD (CasADi)", lambda moved: gradient_descent(casadi.moved_to(moved), WARM_START_ITERATIONS,
                                                             solved), True),
             ("LM (IKProblem)", lambda moved: levenberg_marquardt(
                 IKProblem(rig.skeleton, scene["effectors"], moved), WARM_START_ITERATIONS, solved), False),
             ("PGD (IKProblem)", lambda moved: gradient_descent(
                 IKProblem(rig.skeleton, scene["effectors"], moved), WARM_START_ITERATIONS, solved), False))
    for solver_name, step, fast in cases:
        times, before, after = [], [], []
        for effector in range(len(targets)):            # drag each target in turn, 1 cm along x
            moved = targets.copy()
            moved[effector, 0] += DRAG
            for _ in range(1 if quick or not fast else 20):
                start = time.thread_time()
                run = step(moved)
                times.append((effector, time.thread_time() - start))
            before.append(run.energies[0])
            after.append(run.energy)
        per_target = [min(t for e, t in times if e == effector) for effector in range(len(targets))]
        ms = 1e3 * float(np.median(per_target))
        target = met = None
        if solver_name == DRAG_SOLVER:
            target, met = f"<= {WARM_START_TARGET_MS:g} ms", ms <= WARM_START_TARGET_MS
        rows.append(row("IK warm start", f"hand, 1 cm drag, {WARM_START_ITERATIONS} iterations: {solver_name}"
                        " (CPU)", ms, "ms", target, met,
                        note=f"E {np.median(before):.1e} -> {np.median(after):.1e}",
                        energy_before=float(np.median(before)), energy_after=float(np.median(after))))
    return rows


def measure(quick: bool = False) -> list[dict]:
    """All rows of this benchmark (``quick``: bundled rigs, few iterations, one repeat)."""
    rows, lamp_rows = [], []
    for label, rig in rigs(quick):
        rig_rows, results = solver_rows(label, rig, quick)
        rows += rig_rows
        name = label.replace("course ", "")
        if name in LAMPS:
            if results:
                solver, seconds = min(results.items(), key=lambda item: item[1])
                ms = 1e3 * seconds
                lamp_rows.append(row("IK lamp", f"{label}: best solver from rest to E < 1e-10", ms, "ms",
                                     f"<= {LAMP_TARGET_MS:g} ms", ms <= LAMP_TARGET_MS, note=solver))
            else:
                lamp_rows.append(row("IK lamp", f"{label}: best solver from rest to E < 1e-10", None, "ms",
                                     f"<= {LAMP_TARGET_MS:g} ms", False, note="no solver reached it"))
    return rows + lamp_rows + warm_start_rows(quick)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a smoke run (bundled rigs only)")
    run_module("ik", measure, parser.parse_args().quick)
