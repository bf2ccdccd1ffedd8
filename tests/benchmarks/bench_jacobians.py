"""Benchmark: the kinematic Jacobian of a chain's tip, five ways, as the chain grows.

Run with ``python tests/benchmarks/bench_jacobians.py [--quick]`` (about a
minute; ``make bench`` runs it with the others). Prints a table and writes
build/bench/jacobians.json. For chains of m = 10, 50, 100, 400 bones (one
effector, the tip), milliseconds per Jacobian of

- finite differences (the assignment's ``kinematics_jacobian``, 3m FK calls);
- analytic (``autograder.reference.analytic_jacobian``);
- forward mode (ours, ``forward_mode_jacobian``: 3m tangents down the chain);
- reverse mode (CasADi ``jtimes``, one adjoint sweep per row of J), its
  symbolic build timed on its own row;
- CasADi ``jacobian`` as ``autograder.lab.compiled_ik`` uses it (build on its own row);

then the growth exponent p (seconds ~ m^p) from m = 100 to 400, and the speed-up at 100.
Targets: analytic and automatic differentiation >= 20x faster than finite
differences at m = 100, and growing linearly in m (p <= 1.2; finite
differences are O(m²)). Our forward mode is O(m²) by construction
(each bone carries 3m tangents) and has no target.
"""
import argparse
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parents[1])]

import casadi as ca  # noqa: E402

from autograder import reference  # noqa: E402
from autograder.lab.compiled_ik import CompiledIKProblem, compiled_tips  # noqa: E402
from autograder.lab.symbolic_fk import symbolic_tips  # noqa: E402
from autograder.lab.jacobians import analytic_jacobian, forward_mode_jacobian  # noqa: E402
from bench_rows import best_seconds, row, run_module  # noqa: E402
from kinlib.random_skeleton import random_pose, random_skeleton  # noqa: E402

SIZES = (10, 50, 100, 400)
QUICK_SIZES = (10, 50)
SPEEDUP_AT = 100
TARGET_SPEEDUP = 20
LINEAR = 1.2               # "grows linearly": exponent at most this


def chain(m, seed=0):
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng, m, shuffle=False, root_probability=0.0, chain_probability=1.0,
                               limits=False)
    return reference.copy_skeleton_at(skeleton, random_pose(rng, skeleton)), np.array([m - 1])


def seconds_by_method(m, quick):
    """{method: seconds per Jacobian} for the chain of m bones, and the build times."""
    skeleton, b = chain(m)
    a = np.concatenate([bone.xzx for bone in skeleton])
    few = 1 if quick or m > 100 else 3
    times = {
        "finite differences": best_seconds(lambda: reference.kinematics_jacobian(skeleton, b), 1, warm_up=m <= 100),
        "analytic": best_seconds(lambda: analytic_jacobian(skeleton, b), 3 if quick else 20),
        "forward mode (ours)": best_seconds(lambda: forward_mode_jacobian(skeleton, b), few),
    }
    start = time.perf_counter()
    A, x = symbolic_tips(skeleton, b)
    reverse = ca.Function("JT", [A], [ca.jtimes(x, A, ca.SX.eye(x.shape[0]), True)])
    builds = {"reverse mode (CasADi jtimes)": time.perf_counter() - start}
    times["reverse mode (CasADi jtimes)"] = best_seconds(lambda: reverse(a), 3 if quick else 100)
    start = time.perf_counter()
    compiled_tips(skeleton, b)
    problem = CompiledIKProblem(skeleton, b, np.zeros(3))
    builds["CasADi jacobian (compiled_ik)"] = time.perf_counter() - start
    times["CasADi jacobian (compiled_ik)"] = best_seconds(
        lambda: problem._tips_jacobian.evaluate(a), 3 if quick else 100)
    return times, builds


def measure(quick: bool = False) -> list[dict]:
    """All rows of this benchmark (``quick``: m = 10 and 50 only, growth between them)."""
    sizes = QUICK_SIZES if quick else SIZES
    seconds, rows = {}, []
    for m in sizes:
        times, builds = seconds_by_method(m, quick)
        seconds[m] = times
        for method, value in times.items():
            rows.append(row("Jacobian", f"m = {m}: {method}", 1e3 * value, "ms", m=m, method=method))
        for method, value in builds.items():
            rows.append(row("Jacobian", f"m = {m}: {method}, symbolic build (once)", 1e3 * value, "ms",
                            m=m, method=method))
    small, large = sizes[-2], sizes[-1]
    for method in seconds[large]:
        p = float(np.log(seconds[large][method] / seconds[small][method]) / np.log(large / small))
        linear_target = method not in ("finite differences", "forward mode (ours)")
        rows.append(row("Jacobian growth", f"{method}: exponent p, seconds ~ m^p, m = {small}..{large}",
                        p, "p", f"<= {LINEAR}" if linear_target else None,
                        p <= LINEAR if linear_target else None, method=method))
    at = SPEEDUP_AT if SPEEDUP_AT in seconds else sizes[-1]
    for method in seconds[at]:
        if method in ("finite differences", "forward mode (ours)"):
            continue
        speedup = seconds[at]["finite differences"] / seconds[at][method]
        rows.append(row("Jacobian speed-up", f"{method} vs finite differences, m = {at}", speedup, "x",
                        f">= {TARGET_SPEEDUP}x", speedup >= TARGET_SPEEDUP, method=method))
    return rows


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a smoke run (m = 10 and 50)")
    run_module("jacobians", measure, parser.parse_args().quick)
