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


def race_figure(runs, title: str, figure=None, font_px: float | None = None,
                budget_s: float | None = None):
    """Energy against iteration and against wall time, one line per Run.

    Both axes of the wall-time plot are logarithmic, so a solver done in a
    millisecond and one that takes seconds are both readable; points at time
    0 (a start) are left out there. IPOPT is drawn against its own
    iterations (``ipopt_energies``) on the left and, on the right, at the
    times its iterations ended (its energies there: the best so far). Energies
    of 0 are drawn at 1e-30.

    Parameters
    ----------
    runs : list of solvers.Run
    title : str
    figure : matplotlib Figure or None
        Drawn into; None: a new ``matplotlib.figure.Figure`` (10 x 3.6 in).
    font_px : float or None
        Height of every text in pixels at the figure's dpi (``figure.dpi``):
        draw the figure at the size and dpi it is shown at, and this is the
        text height as shown. None: matplotlib's default sizes.
    budget_s : float or None
        Draw the time budget as a vertical line on the wall-time plot.

    Returns
    -------
    The matplotlib Figure.
    """
    if figure is None:
        from matplotlib.figure import Figure

        figure = Figure(figsize=(10, 3.6))
    size = None if font_px is None else font_px * 72.0 / figure.dpi     # points
    by_iteration, by_time = figure.subplots(1, 2)
    for run in runs:
        name = run.solver.split(" (")[0]
        energies = np.maximum(run.energies, 1e-30)
        times = 1e3 * np.asarray(run.seconds)
        timed = times > 0
        style = "o--" if run.ipopt_energies else "-"
        iterates = np.maximum(run.ipopt_energies, 1e-30) if run.ipopt_energies else energies
        line, = by_iteration.semilogy(iterates, style, markersize=3, label=name)
        by_time.loglog(times[timed], energies[timed], style, markersize=3, color=line.get_color())
    if budget_s is not None:
        by_time.axvline(1e3 * budget_s, color="0.4", linestyle=":", linewidth=1.5)
        by_time.annotate("budget", (1e3 * budget_s, 1), xycoords=("data", "axes fraction"),
                         ha="right", va="top", rotation=90, color="0.4", fontsize=size)
    by_iteration.set_xlabel("iteration", fontsize=size)
    by_iteration.set_ylabel("energy E", fontsize=size)
    by_time.set_xlabel("wall time (ms)", fontsize=size)
    for axes in (by_iteration, by_time):
        axes.tick_params(which="both", labelsize=size)
        _plain_log_labels(axes.yaxis, "{:.0e}")
        _plain_labels_within_a_decade(axes)
    _plain_log_labels(by_time.xaxis, "{:g}")
    figure.legend(*by_iteration.get_legend_handles_labels(), loc="outside lower center", ncols=4,
                  fontsize=size if size is not None else "small", frameon=False)
    figure.suptitle(title, fontsize=size)
    figure.set_layout_engine("constrained")
    return figure


def _plain_log_labels(axis, form: str):
    """At most 7 labelled decades on a logarithmic axis, in plain text (``form``, e.g.
    "{:.0e}": 1e-10), and no minor ticks. Matplotlib's defaults (mathtext labels, 8
    minor ticks a decade over up to 30 decades of energy) made the SVG take 2-3.5 s
    here, most of the wait after a fast race."""
    from matplotlib import ticker

    axis.set_major_locator(ticker.LogLocator(numticks=7))
    axis.set_major_formatter(ticker.FuncFormatter(lambda value, _: form.format(value)))
    axis.set_minor_locator(ticker.NullLocator())


def _plain_labels_within_a_decade(axes):
    """Energies within one decade (out of reach: E stays near its start) get plain
    numbers such as 1191 on the y axis instead of logarithmic minor labels (1.19 x 10^3)."""
    from matplotlib import ticker

    low, high = axes.get_ylim()
    if high < 10 * low:
        axes.yaxis.set_major_locator(ticker.MaxNLocator(5))
        axes.yaxis.set_major_formatter(ticker.FuncFormatter(lambda value, _: f"{value:.5g}"))
        axes.yaxis.set_minor_formatter(ticker.NullFormatter())
