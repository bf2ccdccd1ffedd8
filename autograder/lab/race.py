"""The four IK solvers raced side by side: projected gradient descent,
Gauss-Newton, Levenberg-Marquardt (compiled, ``native``) and IPOPT's exact
optimum (``exact_ik.ipopt``), and the figure of their energies.
"""
from __future__ import annotations

import numpy as np

from . import native
from .exact_ik import ipopt
from .solvers import CONVERGED, IKProblem, gradient_descent, iterations_to


def compare_solvers(rig, targets, iterations: int = 100, z0=None, plot: bool = True,
                    starts: int = 8, effectors=None):
    """Race the four solvers on ``rig`` towards ``targets`` (k, 3) from ``z0`` (rest).

    Parameters
    ----------
    rig : kinlib Rig; its ``ik_constraints`` are the effectors
    targets : (k, 3) or (3k,) array
    iterations : int
        Iterations of projected gradient descent, Gauss-Newton and (per
        start) Levenberg-Marquardt.
    z0 : (3m,) array or None (the rest pose)
    plot : bool
        Draw energy against iteration and against wall time (matplotlib).
    effectors : (k,) ints or None
        The bones whose tips go to the targets; None: ``rig.ik_constraints``.
    starts : int
        IPOPT and Levenberg-Marquardt take the best of ``starts`` starts
        (z0 first, then ``random_starts``): from rest both can stop at a
        constrained local minimum, and IPOPT is here to give the optimum.
        Levenberg-Marquardt stops early once E < REACHED.

    Returns
    -------
    list of Run: PGD, Gauss-Newton, Levenberg-Marquardt, IPOPT. Also prints
    a table: final energy, iterations to E < CONVERGED and wall time. Gauss-Newton
    and Levenberg-Marquardt run compiled (``autograder.lab.native``: the same
    iterates as ``gauss_newton`` and ``levenberg_marquardt``, without Python
    in the loop), or these very functions where no C compiler is found.
    """
    effectors = rig.ik_constraints if effectors is None else effectors
    if not np.asarray(effectors).size:
        raise ValueError(f"compare_solvers: rig {rig.name!r} has no IK effectors: pass effectors")
    problem = IKProblem(rig.skeleton, effectors, targets)
    z0 = np.zeros(3 * len(rig.skeleton)) if z0 is None else np.asarray(z0, dtype=float)
    # Gauss-Newton and Levenberg-Marquardt in one compiled call each (autograder.lab.native: the
    # same iterates as gauss_newton and levenberg_marquardt here, tested; these when no compiler)
    compiled = native.prepared(rig.skeleton, effectors)
    runs = [gradient_descent(problem, iterations, z0),
            compiled.solve(problem.targets, z0, method="GN", iterations=iterations),
            compiled.solve(problem.targets, z0, method="LM", iterations=iterations, starts=starts),
            ipopt(problem, z0, starts=starts)]
    print(f"{'solver':44s} {'energy':>12s} {f'iterations to E<{CONVERGED:g}':>22s} {'seconds':>8s}")
    for run in runs:
        reached = iterations_to(run)
        print(f"{run.solver:44s} {run.energy:12.4g} {str(reached) if reached is not None else '-':>22s}"
              f" {run.seconds[-1]:8.3f}")
    if plot:
        import matplotlib.pyplot as plt

        race_figure(runs, f"{rig.name}: IK solvers from the rest pose", figure=plt.figure(figsize=(11, 3.8)))
        plt.show()
    return runs


def race_figure(runs, title: str, figure=None):
    """Energy against iteration and against wall time (log scale), one line per Run.

    IPOPT is drawn against its own iterations (``ipopt_energies``) on the
    left and as its start and end on the right (its iterations are not timed
    one by one). Energies of 0 are drawn at 1e-30. Returns the matplotlib
    Figure (a new ``matplotlib.figure.Figure`` unless ``figure`` is given).
    """
    if figure is None:
        from matplotlib.figure import Figure

        figure = Figure(figsize=(10, 3.6))
    by_iteration, by_time = figure.subplots(1, 2)
    for run in runs:
        name = run.solver.split(" (")[0]
        if run.ipopt_energies:
            by_iteration.semilogy(np.maximum(run.ipopt_energies, 1e-30), "o--", markersize=3, label=name)
            by_time.semilogy(1e3 * np.asarray(run.seconds), np.maximum(run.energies, 1e-30), "o--", label=name)
        else:
            by_iteration.semilogy(np.maximum(run.energies, 1e-30), "-", label=name)
            by_time.semilogy(1e3 * np.asarray(run.seconds), np.maximum(run.energies, 1e-30), "-", label=name)
    by_iteration.set(xlabel="iteration", ylabel="energy E")
    by_time.set(xlabel="wall time (ms)")
    by_iteration.legend(fontsize="small")
    figure.suptitle(title)
    figure.set_layout_engine("constrained")
    return figure
