"""Exact constrained IK: CasADi builds the FK of a skeleton symbolically and
IPOPT (bundled with the casadi wheel) minimises the energy within the limits.

This lives with the TAs: a symbolic forward kinematics is the FK solution.
Judge the answer by its residual and KKT values, not by IPOPT's status
alone: on an unreachable target IPOPT reports success at the best point on
the limits, which is right, but so it does when stuck.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .solvers import REACHED, IKProblem, Run, checked_targets, random_starts
from .symbolic_fk import symbolic_tips

NO_LIMIT = 1e9   # |limits| beyond this are treated as no limit
# IPOPT's box for an angle without limits. Rotations repeat every 360°, so a
# window wider than 360° loses no pose; an unbounded angle the tips do not
# depend on (a tip bone's own twist) would otherwise let IPOPT's iterates
# run off to 1e20 ("Diverging_Iterates") on a flat direction.
UNLIMITED_WINDOW = 540.0


@dataclass
class ExactIK:
    angles: np.ndarray
    energy: float
    status: str
    iterations: int
    seconds: float
    kkt: float            # largest violation of the bound-constrained optimality conditions
    objective: list       # IPOPT's energy after each of its iterations (index 0: the start), best start


def _limits(skeleton):
    lower = np.concatenate([bone.xzx_min for bone in skeleton])
    upper = np.concatenate([bone.xzx_max for bone in skeleton])
    return np.where(lower < -NO_LIMIT, -np.inf, lower), np.where(upper > NO_LIMIT, np.inf, upper)


def solve_exact_ik(skeleton, b, targets, z0=None, starts: int = 1, seed: int = 0) -> ExactIK:
    """Minimise Σ ||x_b(A) - q||² within the joint limits with IPOPT.

    ``starts > 1`` adds random starts within the limits; the best is kept,
    and the starts stop at the first with E < REACHED (the target is reached:
    no start can do better than rounding).
    The starts are ``autograder.lab.solvers.random_starts``: Levenberg-Marquardt
    with the same ``starts`` and ``seed`` begins from the same points.
    """
    begin = time.perf_counter()
    targets = checked_targets(targets, b, "solve_exact_ik: targets")
    A, x = symbolic_tips(skeleton, b)
    residual = x - ca.DM(targets)
    energy = ca.dot(residual, residual)
    solver = ca.nlpsol("ik", "ipopt", {"x": A, "f": energy},
                       {"ipopt.print_level": 0, "print_time": 0, "ipopt.sb": "yes",
                        "ipopt.tol": 1e-14, "ipopt.max_iter": 3000})
    gradient = ca.Function("gradient", [A], [ca.gradient(energy, A)])
    lower, upper = _limits(skeleton)
    first = np.zeros(A.shape[0]) if z0 is None else np.asarray(z0, dtype=float)
    guesses = random_starts(IKProblem(skeleton, b, targets), first, starts, seed)
    best = None
    box_lower = np.where(np.isinf(lower), -UNLIMITED_WINDOW, lower)
    box_upper = np.where(np.isinf(upper), UNLIMITED_WINDOW, upper)
    for guess in guesses:
        solution = solver(x0=np.clip(guess, box_lower, box_upper), lbx=box_lower, ubx=box_upper)
        angles = np.clip(np.array(solution["x"]).reshape(-1), lower, upper)
        value = float(solution["f"])
        if best is None or value < best[1]:
            best = (angles, value, solver.stats())
            best[2]["objective"] = [float(e) for e in best[2]["iterations"]["obj"]]
        if value < REACHED:
            break
    angles, value, stats = best
    g = np.array(gradient(angles)).reshape(-1)
    # Optimality with bounds: the projected gradient step must vanish.
    kkt = float(np.max(np.abs(np.clip(angles - g, lower, upper) - angles), initial=0.0))
    return ExactIK(angles=angles, energy=value, status=stats["return_status"],
                   iterations=int(stats["iter_count"]), seconds=time.perf_counter() - begin, kkt=kkt,
                   objective=stats["objective"])


def ipopt(problem: IKProblem, z0, starts: int = 1, seed: int = 0) -> Run:
    """IPOPT's exact optimum as a ``solvers.Run``, best of ``starts`` (``random_starts``).

    The Run has two points, the start and the end (wall time includes
    building the symbolic problem); ``run.ipopt_energies`` is IPOPT's energy
    after each of its own iterations for the best start.
    """
    start = time.perf_counter()
    result = solve_exact_ik(problem.skeleton, problem.b, problem.targets, z0=z0, starts=starts,
                            seed=seed)
    run = Run(f"IPOPT ({result.iterations} iterations, {result.status})", result.angles)
    run.energies = [problem.energy(problem.project(z0)), result.energy]
    run.seconds = [0.0, time.perf_counter() - start]
    run.ipopt_energies = result.objective
    return run
