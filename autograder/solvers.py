"""IK beyond projected gradient descent: Gauss-Newton, Levenberg-Marquardt,
and a comparison with the exact optimum (IPOPT).

All work on an ``IKProblem``: the energy ``E(A) = ||r(A)||²`` with residual
``r(A) = x(A) - q`` (tips minus targets), its Jacobian ``J = dr/dA``
(analytic, ``autograder.jacobians``) and the projection onto the limits.

Gauss-Newton replaces the Hessian of E by ``2 JᵀJ``: the step solves
``min ||J dz + r||`` (least norm, ``lstsq``), then the assignment's line
search (from max_step = 1, the full Gauss-Newton step) and the projection.
Near a singular configuration (an arm stretched towards a target out of
reach) JᵀJ is nearly singular and the steps become huge and useless: the
line search halves them to nothing and the method stalls.

Levenberg-Marquardt blends in gradient descent: ``(JᵀJ + λ I) dz = -Jᵀ r``
(solved as the least-squares problem ``min ||J dz + r||² + λ ||dz||²``).
Damping rule: start at λ = 1e-3 · max diag(JᵀJ); after each line search
from max_step = 1, a full step (σ = 1) divides λ by 3, a shortened step
multiplies it by 2, and no step at all multiplies it by 10 and tries again.
Large λ gives short gradient steps, small λ Gauss-Newton steps.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from . import reference as R
from .jacobians import analytic_jacobian


@dataclass
class IKProblem:
    skeleton: list
    b: np.ndarray
    targets: np.ndarray

    def __post_init__(self):
        self.b = np.asarray(self.b, dtype=int).reshape(-1)
        self.targets = np.asarray(self.targets, dtype=float).reshape(-1)
        self.lower = np.concatenate([bone.xzx_min for bone in self.skeleton])
        self.upper = np.concatenate([bone.xzx_max for bone in self.skeleton])

    def residual(self, A) -> np.ndarray:
        return R.transformed_tips(R.copy_skeleton_at(self.skeleton, A), self.b) - self.targets

    def jacobian(self, A) -> np.ndarray:
        return analytic_jacobian(R.copy_skeleton_at(self.skeleton, A), self.b)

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
        z = R.projected_gradient_descent(problem.energy, problem.gradient, problem.project, 1, z)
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
    """dz minimising ||J dz + r||² + damping ||dz||² over the free angles (0 elsewhere)."""
    Jf = J[:, free]
    if damping > 0:
        Jf = np.vstack([Jf, np.sqrt(damping) * np.eye(Jf.shape[1])])
        r = np.concatenate([r, np.zeros(Jf.shape[1])])
    dz = np.zeros(J.shape[1])
    dz[free] = np.linalg.lstsq(Jf, -r, rcond=None)[0]
    return dz


def gauss_newton(problem: IKProblem, iterations: int, z0) -> Run:
    start, z = time.perf_counter(), problem.project(z0)
    run = Run("Gauss-Newton", z)
    _record(run, start, z, problem)
    for _ in range(iterations):
        J, r = problem.jacobian(z), problem.residual(z)
        dz = _step(J, r, free_angles(problem, z, 2 * J.T @ r))
        sigma = R.line_search(problem.energy, problem.project, z, dz, 1.0)
        z = problem.project(z + sigma * dz)
        _record(run, start, z, problem)
    run.angles = z
    return run


def levenberg_marquardt(problem: IKProblem, iterations: int, z0) -> Run:
    start, z = time.perf_counter(), problem.project(z0)
    run = Run("Levenberg-Marquardt", z)
    _record(run, start, z, problem)
    damping = None
    for _ in range(iterations):
        J, r = problem.jacobian(z), problem.residual(z)
        if damping is None:
            damping = 1e-3 * max(float(np.max(np.sum(J * J, axis=0))), 1e-12)
        # (JᵀJ + λI) dz = -Jᵀr, solved as the least-squares problem it is the
        # normal equation of: well posed even when λ is tiny.
        dz = _step(J, r, free_angles(problem, z, 2 * J.T @ r), damping)
        sigma = R.line_search(problem.energy, problem.project, z, dz, 1.0)
        if sigma == 1.0:
            damping /= 3
        elif sigma > 0:
            damping *= 2
        else:
            damping *= 10
        z = problem.project(z + sigma * dz)
        _record(run, start, z, problem)
    run.angles = z
    return run


def ipopt(problem: IKProblem, z0, starts: int = 1) -> Run:
    from .exact_ik import solve_exact_ik

    start = time.perf_counter()
    result = solve_exact_ik(problem.skeleton, problem.b, problem.targets, z0=z0, starts=starts)
    run = Run(f"IPOPT ({result.iterations} iterations, {result.status})", result.angles)
    run.energies = [problem.energy(problem.project(z0)), result.energy]
    run.seconds = [0.0, time.perf_counter() - start]
    return run


def compare_solvers(rig, targets, iterations: int = 100, z0=None, plot: bool = True):
    """Race the four solvers on ``rig`` towards ``targets`` (k, 3) from ``z0`` (rest).

    Returns the list of Runs; prints a table and, with ``plot``, draws energy
    against iteration and against wall time (matplotlib).
    """
    problem = IKProblem(rig.skeleton, rig.ik_constraints, targets)
    z0 = np.zeros(3 * len(rig.skeleton)) if z0 is None else np.asarray(z0, dtype=float)
    runs = [gradient_descent(problem, iterations, z0), gauss_newton(problem, iterations, z0),
            levenberg_marquardt(problem, iterations, z0), ipopt(problem, z0)]
    print(f"{'solver':44s} {'energy':>12s} {'iterations to E<1e-10':>22s} {'seconds':>8s}")
    for run in runs:
        reached = next((k for k, e in enumerate(run.energies) if e < 1e-10), None)
        print(f"{run.solver:44s} {run.energy:12.4g} {str(reached) if reached is not None else '-':>22s}"
              f" {run.seconds[-1]:8.3f}")
    if plot:
        import matplotlib.pyplot as plt

        figure, (by_iteration, by_time) = plt.subplots(1, 2, figsize=(11, 3.8))
        for run in runs:
            energies = np.maximum(run.energies, 1e-30)
            style = "o" if run.solver.startswith("IPOPT") else "-"
            by_iteration.semilogy(np.arange(len(energies)) if style == "-" else [0, len(runs[0].energies) - 1],
                                  energies, style, label=run.solver.split(" (")[0])
            by_time.semilogy(run.seconds, energies, style, label=run.solver.split(" (")[0])
        by_iteration.set(xlabel="iteration", ylabel="energy E")
        by_time.set(xlabel="wall time (s)")
        by_iteration.legend()
        figure.suptitle(f"{rig.name}: IK solvers from the rest pose")
        plt.show()
    return runs
