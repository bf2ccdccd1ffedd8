"""Exact constrained IK: CasADi builds the FK of a skeleton symbolically and
IPOPT (bundled with the casadi wheel) minimises the energy within the limits.

This lives with the TAs: a symbolic forward kinematics is the FK solution.
Judge the answer by its residual and KKT values, not by IPOPT's status: it
reports success at the best point on the limits, and also when stuck.
IPOPT's problem is built once per (skeleton, effectors), the targets a
parameter (``ipopt_solver``; ``ExactIK.build_seconds`` says what it cost).
``solve_exact_ik(..., max_seconds=s)`` stops IPOPT ``s`` seconds after the call
began (build included), through its iteration callback (``Deadline``).
Design notes: docs/internals.md, section autograder/lab/exact_ik.py.
"""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from .compiled_ik import _fingerprint
from .solvers import REACHED, IKProblem, Run, checked_targets, random_starts
from .symbolic_fk import symbolic_tips

NO_LIMIT = 1e9   # |limits| beyond this are treated as no limit
# IPOPT's box for an angle without limits. Rotations repeat every 360°, so a
# window wider than 360° loses no pose; an unbounded angle the tips do not
# depend on (a tip bone's own twist) would otherwise let IPOPT's iterates
# run off to 1e20 ("Diverging_Iterates") on a flat direction.
UNLIMITED_WINDOW = 540.0
MAX_SOLVE_S = 60.0
"""IPOPT's ``max_wall_time`` and ``max_cpu_time``: no single solve runs longer."""
STOPPED = ("User_Requested_Stop", "Maximum_WallTime_Exceeded", "Maximum_CpuTime_Exceeded")
"""IPOPT's statuses of a solve stopped by the clock (``ExactIK.stopped_by`` is then "time budget")."""
_SOLVERS = {}            # _fingerprint(skeleton, b) -> IpoptSolver
_CACHE_SIZE = 16


class Deadline(ca.Callback):
    """IPOPT's iteration callback: stops the solve once ``perf_counter() > deadline``.

    Also records ``(perf_counter(), energy)`` after each IPOPT iteration in
    ``log`` (the race draws IPOPT against wall time from it) and calls
    ``tick()`` (if set) so a caller can show progress.
    """

    def __init__(self, angles: int, parameters: int):
        ca.Callback.__init__(self)
        self.angles, self.parameters = angles, parameters
        self.deadline, self.log, self.tick = float("inf"), [], None
        self.construct("deadline", {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "stop"

    def get_sparsity_in(self, i):
        name = ca.nlpsol_out(i)
        if name == "f":
            return ca.Sparsity.scalar()
        if name in ("x", "lam_x"):
            return ca.Sparsity.dense(self.angles)
        if name in ("p", "lam_p"):
            return ca.Sparsity.dense(self.parameters)
        return ca.Sparsity(0, 0)

    def eval(self, arg):
        now = time.perf_counter()
        self.log.append((now, float(arg[1])))          # nlpsol_out: x, f, g, ...
        if self.tick is not None:
            self.tick()
        return [1 if now > self.deadline else 0]


@dataclass
class IpoptSolver:
    """IPOPT's problem for one (skeleton, effectors), targets as the parameter ``p``."""
    solver: ca.Function
    gradient: ca.Function     # gradient(A, q) of the energy
    deadline: Deadline
    build_seconds: float
    lock: threading.Lock = field(default_factory=threading.Lock)   # one solve at a time (one Deadline)


def ipopt_solver(skeleton, b) -> tuple[IpoptSolver, bool]:
    """The kept ``IpoptSolver`` of (skeleton, b), built on first use; ``(solver, built_now)``."""
    key = _fingerprint(skeleton, b)
    if key in _SOLVERS:
        return _SOLVERS[key], False
    begin = time.perf_counter()
    A, x = symbolic_tips(skeleton, b)
    q = ca.SX.sym("q", x.shape[0])
    residual = x - q
    energy = ca.dot(residual, residual)
    deadline = Deadline(A.shape[0], x.shape[0])
    solver = ca.nlpsol("ik", "ipopt", {"x": A, "p": q, "f": energy},
                       {"ipopt.print_level": 0, "print_time": 0, "ipopt.sb": "yes",
                        "ipopt.tol": 1e-14, "ipopt.max_iter": 3000,
                        "ipopt.max_wall_time": MAX_SOLVE_S, "ipopt.max_cpu_time": MAX_SOLVE_S,
                        "iteration_callback": deadline})
    gradient = ca.Function("gradient", [A, q], [ca.gradient(energy, A)])
    if len(_SOLVERS) >= _CACHE_SIZE:
        _SOLVERS.clear()
    _SOLVERS[key] = IpoptSolver(solver, gradient, deadline, time.perf_counter() - begin)
    return _SOLVERS[key], True


@dataclass
class ExactIK:
    angles: np.ndarray
    energy: float
    status: str
    iterations: int
    seconds: float
    kkt: float            # largest violation of the bound-constrained optimality conditions
    objective: list       # IPOPT's energy after each of its iterations (index 0: the start), best start
    stopped_by: str = ""  # "time budget" when max_seconds ended it
    starts_run: int = 1
    build_seconds: float = 0.0   # of IPOPT's problem, in this call (0: it was built before)
    trace: list = None    # (seconds since the call, best energy so far) after each IPOPT iteration


def _limits(skeleton):
    lower = np.concatenate([bone.xzx_min for bone in skeleton])
    upper = np.concatenate([bone.xzx_max for bone in skeleton])
    return np.where(lower < -NO_LIMIT, -np.inf, lower), np.where(upper > NO_LIMIT, np.inf, upper)


def solve_exact_ik(skeleton, b, targets, z0=None, starts: int = 1, seed: int = 0,
                   max_seconds: float | None = None, tick=None) -> ExactIK:
    """Minimise Σ ||x_b(A) - q||² within the joint limits with IPOPT.

    ``starts > 1`` adds random starts within the limits; the best is kept,
    and the starts stop at the first with E < REACHED (the target is reached:
    no start can do better than rounding).
    The starts are ``autograder.lab.solvers.random_starts``: Levenberg-Marquardt
    with the same ``starts`` and ``seed`` begins from the same points.

    ``max_seconds`` (None: no budget): the solve stops once this many seconds
    have passed since the call (building IPOPT's problem included, see the
    module docstring), after the IPOPT iteration running then, with the best
    angles so far and ``stopped_by == "time budget"``. ``tick()`` is called
    after each IPOPT iteration (progress).
    """
    begin = time.perf_counter()
    targets = checked_targets(targets, b, "solve_exact_ik: targets")
    if max_seconds is not None and not max_seconds > 0:
        raise ValueError(f"solve_exact_ik: max_seconds must be > 0 or None, got {max_seconds!r}")
    built, built_now = ipopt_solver(skeleton, b)
    with built.lock:
        return _solve(built, built_now, skeleton, b, targets, z0, starts, seed, max_seconds, tick, begin)


def _solve(built, built_now, skeleton, b, targets, z0, starts, seed, max_seconds, tick, begin) -> ExactIK:
    """``solve_exact_ik`` with its IPOPT problem ``built`` (and its lock held)."""
    watch = built.deadline
    watch.deadline = float("inf") if max_seconds is None else begin + max_seconds
    watch.log, watch.tick = [], tick
    lower, upper = _limits(skeleton)
    first = np.zeros(3 * len(skeleton)) if z0 is None else np.asarray(z0, dtype=float)
    guesses = random_starts(IKProblem(skeleton, b, targets), first, starts, seed)
    best, stopped_by, starts_run = None, "", 0
    box_lower = np.where(np.isinf(lower), -UNLIMITED_WINDOW, lower)
    box_upper = np.where(np.isinf(upper), UNLIMITED_WINDOW, upper)
    try:
        for guess in guesses:
            if best is not None and time.perf_counter() > watch.deadline:
                stopped_by = "time budget"      # the guard around the calls: no start after the deadline
                break
            solution = built.solver(x0=np.clip(guess, box_lower, box_upper), p=targets,
                                    lbx=box_lower, ubx=box_upper)
            starts_run += 1
            stats = built.solver.stats()
            angles = np.clip(np.array(solution["x"]).reshape(-1), lower, upper)
            value = float(solution["f"])
            if best is None or value < best[1]:
                best = (angles, value, stats)
                best[2]["objective"] = [float(e) for e in best[2]["iterations"]["obj"]]
            if stats["return_status"] in STOPPED:
                stopped_by = "time budget"
                break
            if value < REACHED:
                break
    finally:
        log, watch.log, watch.tick, watch.deadline = watch.log, [], None, float("inf")
    angles, value, stats = best
    g = np.array(built.gradient(angles, targets)).reshape(-1)
    # Optimality with bounds: the projected gradient step must vanish.
    kkt = float(np.max(np.abs(np.clip(angles - g, lower, upper) - angles), initial=0.0))
    best_so_far = np.minimum.accumulate([e for _, e in log]) if log else []
    trace = [(t - begin, float(e)) for (t, _), e in zip(log, best_so_far)]
    return ExactIK(angles=angles, energy=value, status=stats["return_status"],
                   iterations=int(stats["iter_count"]), seconds=time.perf_counter() - begin, kkt=kkt,
                   objective=stats["objective"], stopped_by=stopped_by, starts_run=starts_run,
                   build_seconds=built.build_seconds if built_now else 0.0, trace=trace)


def ipopt(problem: IKProblem, z0, starts: int = 1, seed: int = 0,
          max_seconds: float | None = None) -> Run:
    """IPOPT's exact optimum as a ``solvers.Run``, best of ``starts`` (``random_starts``).

    The Run's energies are the start's and then the best so far after each
    IPOPT iteration (every start's), at the wall time then (since the call:
    the first call for a skeleton includes building IPOPT's problem);
    ``run.ipopt_energies`` is IPOPT's energy after each of its own iterations
    for the best start; ``run.stopped_by`` is "" or "time budget"
    (``max_seconds``, as in ``solve_exact_ik``).
    """
    result = solve_exact_ik(problem.skeleton, problem.b, problem.targets, z0=z0, starts=starts,
                            seed=seed, max_seconds=max_seconds)
    return run_of(result, problem, z0)


def run_of(result: ExactIK, problem: IKProblem, z0, name: str | None = None) -> Run:
    """``result`` as a ``solvers.Run`` from ``z0`` (see ``ipopt``); ``name`` replaces its solver name."""
    run = Run(name or f"IPOPT ({result.iterations} iterations, {result.status})", result.angles)
    run.energies = [problem.energy(problem.project(z0))] + [e for _, e in result.trace]
    run.seconds = [0.0] + [t for t, _ in result.trace]
    if len(run.energies) == 1 or run.energies[-1] != result.energy:
        run.energies.append(result.energy)
        run.seconds.append(result.seconds)
    run.seconds[-1] = result.seconds          # the whole call, the last start's wind-up included
    run.ipopt_energies = result.objective
    run.stopped_by = result.stopped_by
    run.build_seconds = result.build_seconds
    return run
