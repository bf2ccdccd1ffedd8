"""IK beyond projected gradient descent: Gauss-Newton and Levenberg-Marquardt
(raced against the exact optimum, IPOPT, in ``race.py``).

All work on an ``IKProblem``: the energy ``E(A) = ||r(A)||²`` with residual
``r(A) = x(A) - q`` (tips minus targets, shape (3k,)), its Jacobian
``J = dr/dA`` (3k, 3m; ``autograder.reference.analytic_jacobian``) and the
projection onto the limits. ``gradient_descent``, ``gauss_newton`` and
``levenberg_marquardt(..., starts=n)`` return a ``Run``; angles on a limit
are held by ``free_angles`` and ``bounded_step``.
Design notes (the damping rule, the limits): docs/internals.md, section autograder/lab/solvers.py.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .. import reference
from ..reference.analytic_jacobian import analytic_jacobian


# Largest |target coordinate| accepted: squared distances of ones near 1e160
# overflow to inf (E = inf, NaN steps); every rig is metres, not 1e100.
MAX_TARGET = 1e100

# The two energy levels the IK tools share (E = sum of squared tip-to-target distances):
REACHED = 1e-20
"""An energy this small is zero up to rounding: the targets are reached (tips within
1e-10). Multi-start solves stop once the best energy is below it."""
CONVERGED = 1e-10
"""The level the solver comparisons count iterations to (``iterations_to``): below it
a run counts as having reached the target."""


def checked_targets(targets, b, where: str = "targets") -> np.ndarray:
    """``targets`` as a (3k,) float array for the k effector bones ``b``.

    Parameters
    ----------
    targets : (k, 3) or (3k,) array_like of float
    b : (k,) array_like of int
    where : str
        The argument's name in messages, e.g. ``"solve_exact_ik: targets"``.

    Raises
    ------
    ValueError
        Naming ``where``: not numbers, not 3 per effector, NaN, infinite or
        beyond ``MAX_TARGET`` (LAPACK would fail on NaN with noise on stderr,
        and the energy of huge targets is inf).
    """
    try:
        q = np.asarray(targets, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{where}: expected numbers, got {type(targets).__name__}") from None
    k = np.size(b)
    if q.size != 3 * k or q.shape not in ((3 * k,), (k, 3)):
        raise ValueError(f"{where}: expected shape ({k}, 3) or ({3 * k},) for {k} "
                         f"effector(s), got {q.shape}")
    if not np.all(np.isfinite(q)):
        raise ValueError(f"{where}: contains NaN or infinity: {q.reshape(-1)[:6].tolist()}")
    if q.size and np.max(np.abs(q)) > MAX_TARGET:
        raise ValueError(f"{where}: coordinates beyond ±{MAX_TARGET:g}: "
                         f"{q.reshape(-1)[:6].tolist()}")
    return q.reshape(-1)


@dataclass
class IKProblem:
    skeleton: list
    b: np.ndarray
    targets: np.ndarray

    def __post_init__(self):
        self.b = np.asarray(self.b, dtype=int).reshape(-1)
        self.targets = checked_targets(self.targets, self.b, f"{type(self).__name__}: targets")
        self.lower = np.concatenate([bone.xzx_min for bone in self.skeleton])
        self.upper = np.concatenate([bone.xzx_max for bone in self.skeleton])

    def residual(self, A) -> np.ndarray:
        return reference.transformed_tips(reference.copy_skeleton_at(self.skeleton, A), self.b) - self.targets

    def jacobian(self, A) -> np.ndarray:
        return analytic_jacobian(reference.copy_skeleton_at(self.skeleton, A), self.b)

    def energy(self, A) -> float:
        r = self.residual(A)
        return float(r @ r)

    def gradient(self, A) -> np.ndarray:
        return 2 * self.jacobian(A).T @ self.residual(A)

    def project(self, A) -> np.ndarray:
        return np.clip(np.asarray(A, dtype=float), self.lower, self.upper)


@dataclass
class Run:
    """Energy after each iteration (index 0: the start) and the wall time then."""
    solver: str
    angles: np.ndarray
    energies: list = field(default_factory=list)
    seconds: list = field(default_factory=list)
    ipopt_energies: list = field(default_factory=list)   # IPOPT only: per IPOPT iteration

    @property
    def energy(self) -> float:
        return self.energies[-1]


def _record(run, start, z, problem):
    run.energies.append(problem.energy(z))
    run.seconds.append(time.perf_counter() - start)


def gradient_descent(problem: IKProblem, iterations: int, z0) -> Run:
    """The assignment's projected gradient descent, one recorded iteration at a time."""
    start, z = time.perf_counter(), problem.project(z0)
    run = Run("projected gradient descent", z)
    _record(run, start, z, problem)
    for _ in range(iterations):
        z = reference.projected_gradient_descent(problem.energy, problem.gradient, problem.project, 1, z)
        _record(run, start, z, problem)
    run.angles = z
    return run


def free_angles(problem: IKProblem, z, gradient) -> np.ndarray:
    """Angles the step may change: not held by a limit that the gradient pushes against.

    Leaving the held ones out of the linear solve (rather than projecting a
    step that wanted to move them) keeps Gauss-Newton and Levenberg-Marquardt
    steps useful when many joints sit on their limits, as on the hand.
    """
    held_low = (z <= problem.lower) & (gradient > 0)
    held_high = (z >= problem.upper) & (gradient < 0)
    return ~(held_low | held_high | (problem.lower == problem.upper))


def _step(J, r, free, damping=0.0):
    """dz minimising ||J dz + r||² + damping ||dz||² over the free angles (0 elsewhere).

    The steps of notebook 08's bonus exercises (reference.gauss_newton_step,
    reference.levenberg_marquardt_step) on the free columns of J.
    """
    dz = np.zeros(J.shape[1])
    if damping > 0:
        dz[free] = reference.levenberg_marquardt_step(J[:, free], r, damping)
    else:
        dz[free] = reference.gauss_newton_step(J[:, free], r)
    return dz


def gauss_newton(problem: IKProblem, iterations: int, z0, *, tolerance: float = 1e-13) -> Run:
    """Gauss-Newton with the limits (held angles left out, step projected) and the line search.

    Stops after ``iterations``, at a KKT point (``projected_gradient_norm``
    below ``tolerance``), when E < 1e-30, or when the line search finds no
    step that lowers E: the next iteration would then repeat this one exactly
    (Gauss-Newton has no damping to change), which is how it stalls.
    """
    start, z = time.perf_counter(), problem.project(z0)
    run = Run("Gauss-Newton", z)
    _record(run, start, z, problem)
    for _ in range(iterations):
        J, r = problem.jacobian(z), problem.residual(z)
        gradient = 2 * J.T @ r
        if r @ r < 1e-30 or projected_gradient_norm(problem, z, gradient) < tolerance:
            break
        dz = _step(J, r, free_angles(problem, z, gradient))
        sigma = reference.line_search(problem.energy, problem.project, z, dz, 1.0)
        if sigma == 0:
            break
        z = problem.project(z + sigma * dz)
        _record(run, start, z, problem)
    run.angles = z
    return run


def bounded_step(problem: IKProblem, z, J, r, free, damping=0.0) -> np.ndarray:
    """The damped least-squares step that stays within the limits (an active set).

    Solve ``min ||J dz + r||² + damping ||dz||²`` over the free angles; any
    angle whose step would cross its limit is stopped exactly on it, taken
    out of the free set, and the rest re-solved with that move included.
    Repeats until the step fits (at most once per angle). Unlike projecting
    the step afterwards, the re-solve lets the other angles make up for the
    ones that stopped, so z + dz is feasible and the line search along it
    never needs to cut it.
    """
    free = free.copy()
    fixed = np.zeros_like(z)          # moves of the angles stopped on a limit
    while True:
        dz = fixed + _step(J, r + J @ fixed, free, damping)
        low, high = z + dz < problem.lower, z + dz > problem.upper
        crossing = (low | high) & free
        if not crossing.any():
            return dz
        # stop the one that reaches its limit first along dz (z is feasible,
        # so a crossing angle has dz != 0)
        limit = np.where(low, problem.lower, problem.upper)
        with np.errstate(divide="ignore", invalid="ignore"):
            reach = np.where(crossing, (limit - z) / dz, np.inf)
        first = int(np.argmin(reach))
        fixed[first] = limit[first] - z[first]
        free[first] = False


def projected_gradient_norm(problem: IKProblem, z, gradient) -> float:
    """max |P(z - g) - z|: zero exactly at a point satisfying the bound-constrained KKT conditions."""
    return float(np.max(np.abs(problem.project(z - gradient) - z), initial=0.0))


def levenberg_marquardt(problem: IKProblem, iterations: int, z0, *, starts: int = 1,
                        seed: int = 0, tolerance: float = 1e-13) -> Run:
    """Levenberg-Marquardt with the limits (``bounded_step``) and the line search.

    Parameters
    ----------
    problem : IKProblem (or a subclass with the same methods)
    iterations : int
        At most this many iterations (per start).
    z0 : (3m,) array
        The start, projected onto the limits.
    starts : int
        ``starts > 1`` also runs from ``starts - 1`` random points within the
        limits (``random_starts``, the same points IPOPT gets with the same
        seed) and keeps the best; it stops early once E < REACHED. Needed where
        the rest pose lies in the basin of a local minimum (the course's
        IKEA lamp).
    tolerance : float
        Stop when ``projected_gradient_norm`` is below it (a KKT point), when
        E falls below 1e-30, or when damping above 1e16 still finds no
        decrease (rounding decides the energy).

    Returns
    -------
    Run with the energy after each iteration; with several starts, the best
    energy so far along all of them, one after another.
    """
    begin = time.perf_counter()
    best = None
    for z_start in random_starts(problem, z0, starts, seed):
        run = _levenberg_marquardt_from(problem, iterations, z_start, begin, tolerance)
        if best is None:
            best = run
        else:
            improved = run.energy < best.energy      # before the energies below lower best.energy
            best.energies += list(np.minimum(run.energies, best.energy))
            best.seconds += run.seconds
            if improved:
                best.angles = run.angles
        if best.energy < REACHED:
            break
    return best


def _levenberg_marquardt_from(problem, iterations, z0, begin, tolerance):
    z = problem.project(z0)
    run = Run("Levenberg-Marquardt", z)
    _record(run, begin, z, problem)
    damping = None
    for _ in range(iterations):
        J, r = problem.jacobian(z), problem.residual(z)
        gradient = 2 * J.T @ r
        if r @ r < 1e-30 or projected_gradient_norm(problem, z, gradient) < tolerance:
            break
        if damping is None:
            damping = 1e-3 * max(float(np.max(np.sum(J * J, axis=0))), 1e-12)
        # (JᵀJ + λI) dz = -Jᵀr on the free angles, solved as the least-squares
        # problem it is the normal equation of: well posed even when λ is tiny.
        dz = bounded_step(problem, z, J, r, free_angles(problem, z, gradient), damping)
        sigma = reference.line_search(problem.energy, problem.project, z, dz, 1.0)
        if sigma == 1.0:
            damping /= 3
        elif sigma > 0:
            damping *= 2
        else:
            damping *= 10
            if damping > 1e16:
                break
        z = problem.project(z + sigma * dz)
        _record(run, begin, z, problem)
    run.angles = z
    return run


def random_starts(problem: IKProblem, z0, starts: int, seed: int = 0) -> list:
    """z0 projected, then ``starts - 1`` uniform points within the limits
    (unlimited angles within ±180), from ``numpy.random.default_rng(seed)``."""
    if starts < 1:
        raise ValueError(f"starts must be at least 1, got {starts}")
    rng = np.random.default_rng(seed)
    lower, upper = np.maximum(problem.lower, -180), np.minimum(problem.upper, 180)
    return [problem.project(z0)] + [rng.uniform(lower, upper) for _ in range(starts - 1)]


def iterations_to(run: Run, level: float = CONVERGED):
    """The first iteration after which E < level (None if never); IPOPT counts its own iterations."""
    energies = run.ipopt_energies or run.energies
    return next((k for k, e in enumerate(energies) if e < level), None)
