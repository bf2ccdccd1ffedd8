"""Benchmark: the kinematic Jacobian of a chain's tip, four ways, as the chain grows.

Run with ``make bench``. Prints seconds per Jacobian for chains of m bones
and the growth exponent between the two largest m (expected: finite
differences and forward mode O(m²), analytic O(m) per effector; CasADi's
reverse mode is timed without building the symbolic graph, which is reported
on its own). Writes build/bench/jacobians.json.
"""
import json
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

import casadi as ca  # noqa: E402

from autograder import reference as R  # noqa: E402
from autograder.exact_ik import symbolic_tips  # noqa: E402
from autograder.jacobians import analytic_jacobian, forward_mode_jacobian  # noqa: E402
from kinlib.random_skeleton import random_pose, random_skeleton  # noqa: E402

SIZES = (10, 50, 100, 400)


def chain(m, seed=0):
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng, m, shuffle=False, root_probability=0.0, chain_probability=1.0,
                               limits=False)
    return R.copy_skeleton_at(skeleton, random_pose(rng, skeleton)), np.array([m - 1])


def timed(function, repeat=3):
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


def main():
    rows = {}
    for m in SIZES:
        skeleton, b = chain(m)
        row = {}
        if m <= 100:
            row["finite differences"] = timed(lambda: R.kinematics_jacobian(skeleton, b), 1)
        row["analytic"] = timed(lambda: analytic_jacobian(skeleton, b))
        row["forward mode"] = timed(lambda: forward_mode_jacobian(skeleton, b), 1 if m > 100 else 3)
        start = time.perf_counter()
        A, x = symbolic_tips(skeleton, b)
        function = ca.Function("JT", [A], [ca.jtimes(x, A, ca.SX.eye(x.shape[0]), True)])
        row["reverse mode build (CasADi)"] = time.perf_counter() - start
        a = np.concatenate([bone.xzx for bone in skeleton])
        row["reverse mode (CasADi)"] = timed(lambda: function(a))
        rows[m] = row
    methods = list(rows[SIZES[0]])
    print(f"{'m':>5s} " + " ".join(f"{name:>28s}" for name in methods))
    for m in SIZES:
        print(f"{m:5d} " + " ".join(f"{rows[m].get(name, float('nan')):28.5f}" for name in methods))
    growth = {}
    for name in methods:
        sizes = [m for m in SIZES if name in rows[m]]
        small, large = sizes[-2], sizes[-1]
        growth[name] = float(np.log(rows[large][name] / rows[small][name]) / np.log(large / small))
    print("growth exponent (seconds ~ m^p) between the two largest m:",
          ", ".join(f"{name} {p:.2f}" for name, p in growth.items()))
    out = REPO / "build" / "bench"
    out.mkdir(parents=True, exist_ok=True)
    (out / "jacobians.json").write_text(json.dumps({"seconds": rows, "growth": growth}, indent=1) + "\n")


if __name__ == "__main__":
    main()
