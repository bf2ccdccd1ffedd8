"""race_tab: projected gradient descent, Gauss-Newton, Levenberg-Marquardt
and IPOPT raced from the rest pose to the current IK targets, in seconds.

``race(rig, targets, iterations, budget_s, progress)`` gives each solver at
most ``iterations`` iterations in all (restarts included) and ``budget_s``
seconds of wall time (``run_solver`` stops each at that budget). IPOPT's
problem and the compiled residual and Jacobian (``CompiledIKProblem``) are
built ahead, once per rig, so no solver's budget pays for a build.
``race_table``, ``verdict`` ("out of reach" when no solver gets below
``CONVERGED``) and ``race_svg`` (the energy curves) show the result;
``race_tab(rig, current_targets, ...)`` is the tab.

Design notes: docs/internals.md, section autograder/lab/lecture/race_tab.py.
"""
from __future__ import annotations

import html
import io
import time
import warnings

import ipywidgets as widgets
import numpy as np

from .. import native
from ..compiled_ik import CompiledIKProblem
from ..exact_ik import ipopt_solver, run_of, solve_exact_ik
from ..race import race_figure
from ..solvers import CONVERGED, REACHED, Run, gradient_descent, iterations_to, random_starts
from .ik_tab import SOLVERS

gauss_newton = SOLVERS["Gauss-Newton"]                 # compiled where it can be (ik_tab.SOLVERS)
levenberg_marquardt = SOLVERS["Levenberg-Marquardt"]
from .style import beside

BUDGET_S = 2.0
"""Default wall-time budget of each solver, seconds."""
STARTS = 8
"""Starts of Levenberg-Marquardt and IPOPT (the rest pose first, then ``random_starts``)."""
CHUNK = 10
"""Most iterations of projected gradient descent and Gauss-Newton between looks at the clock."""
TICK_S = 0.1
"""The progress line's elapsed seconds change at most this often."""
SOLVER_NAMES = ("projected gradient descent", "Gauss-Newton", "Levenberg-Marquardt", "IPOPT")
PLOT_DPI = 96
"""CSS pixels per inch: an SVG of w inches is shown w * 96 pixels wide."""
PLOT_SIZE = (1100, 470)
"""Width and height of the curves as shown, CSS pixels (the SVG says so in its style)."""
PLOT_FONT_PX = 20
"""Height of the plot's text as shown, pixels (readable on a projector)."""


class _Budget:
    """The clock of one solver: ``left()`` seconds of ``budget_s``, ``tick()`` reports
    the elapsed seconds to ``report(elapsed)`` at most every ``TICK_S``."""

    def __init__(self, budget_s: float, report=None):
        self.begin = time.perf_counter()
        self.deadline = self.begin + budget_s
        self.report, self._last = report, -np.inf

    def elapsed(self) -> float:
        return time.perf_counter() - self.begin

    def left(self) -> float:
        return self.deadline - time.perf_counter()

    def tick(self):
        now = time.perf_counter()
        if self.report is not None and now - self._last >= TICK_S:
            self._last = now
            self.report(now - self.begin)


def _append(total: Run | None, part: Run, offset: float, best_so_far: bool = False) -> Run:
    """``part`` (its times since ``offset`` seconds into the run) continued after ``total``
    (its start dropped); with ``best_so_far`` the energies are the best reached so far
    (several starts)."""
    seconds = [offset + s for s in part.seconds]
    if total is None:
        return Run(part.solver, part.angles, list(part.energies), seconds)
    energies = part.energies[1:]
    if best_so_far:
        energies = list(np.minimum(energies, total.energy))
        if part.energy < total.energy:
            total.angles = part.angles
    else:
        total.angles = part.angles
    total.energies += list(energies)
    total.seconds += seconds[1:]
    return total


def _compiled(problem, method: str, iterations: int, z, seconds: float) -> Run:
    """One compiled solve (``native``) of at most ``iterations`` and ``seconds``;
    ``run.stopped_by`` "time limit" when the seconds ended it."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)     # the time limit is what we asked for
        return native.prepared(problem.skeleton, problem.b).solve(
            problem.targets, z, method=method, iterations=iterations, time_limit=max(seconds, 1e-3))


def _chunked(method, problem, iterations: int, z0, budget: _Budget):
    """``method`` (gradient_descent or gauss_newton) for ``iterations`` in chunks that fit
    into what is left of ``budget``; ``(Run, stopped_by)``."""
    total, z, left, per_iteration = None, np.asarray(z0, dtype=float), iterations, None
    while left > 0:
        size = min(CHUNK, left)
        if per_iteration:
            size = max(1, min(size, int(budget.left() / per_iteration)))
        offset = budget.elapsed()
        part = method(problem, size, z)
        total = _append(total, part, offset)
        done = len(part.energies) - 1
        per_iteration = (budget.elapsed() - offset) / max(done, 1)
        left -= done
        z = part.angles
        budget.tick()
        if done < size:                 # stopped early: converged or stalled
            return total, ""
        if left > 0 and budget.left() <= 0:
            return total, "time budget"
    return total, ""


def run_solver(name: str, problem, iterations: int, z0, budget_s: float, seed: int = 0,
               progress=None) -> Run:
    """One solver of the race on ``problem`` from ``z0``: at most ``iterations``
    iterations in all and ``budget_s`` seconds (see the module docstring).

    ``progress(elapsed_seconds)`` (optional) is called while it runs, at most
    every ``TICK_S``. Returns a ``solvers.Run``; ``run.stopped_by`` is "" or
    "time budget", ``run.wall_seconds`` the wall time of the whole call.
    """
    budget = _Budget(budget_s, progress)
    stopped_by = ""
    if name == "projected gradient descent" or (name == "Gauss-Newton" and not native.available()):
        method = gradient_descent if name == "projected gradient descent" else gauss_newton
        total, stopped_by = _chunked(method, problem, iterations, z0, budget)
    elif name == "Gauss-Newton":
        part = _compiled(problem, "GN", iterations, z0, budget.left())
        total = _append(None, part, 0.0)
        stopped_by = "time budget" if part.stopped_by else ""
    elif name == "Levenberg-Marquardt":
        total, left = None, iterations
        for z_start in random_starts(problem, z0, STARTS, seed):
            offset = budget.elapsed()
            if native.available():
                part = _compiled(problem, "LM", left, z_start, budget.left())
            else:
                part = levenberg_marquardt(problem, left, z_start)
            total = _append(total, part, offset, best_so_far=True)
            left -= len(part.energies) - 1
            budget.tick()
            if getattr(part, "stopped_by", ""):
                stopped_by = "time budget"
                break
            if total.energy < REACHED or left <= 0:
                break
            if budget.left() <= 0:
                stopped_by = "time budget"
                break
    elif name == "IPOPT":
        total = _ipopt(problem, z0, iterations, budget, seed)
        stopped_by = total.stopped_by
    else:
        raise ValueError(f"run_solver: name must be one of {SOLVER_NAMES}, got {name!r}")
    total.solver = total.solver if name == "IPOPT" else name
    total.stopped_by = stopped_by
    total.wall_seconds = budget.elapsed()
    return total


def _ipopt(problem, z0, iterations, budget: _Budget, seed) -> Run:
    """IPOPT from the same starts as Levenberg-Marquardt, one start at a time, best kept,
    each given what is left of the budget (``solve_exact_ik(max_seconds=...)``)."""
    best, used, count, stopped_by, trace, build = None, 0, 0, "", [], 0.0
    for guess in random_starts(problem, z0, STARTS, seed):
        offset = budget.elapsed()
        result = solve_exact_ik(problem.skeleton, problem.b, problem.targets, z0=guess,
                                max_seconds=max(budget.left(), 1e-3), tick=budget.tick)
        build += result.build_seconds
        so_far = np.inf if best is None else best.energy
        trace += [(offset + t, min(e, so_far)) for t, e in result.trace]
        used, count = used + result.iterations, count + 1
        if best is None or result.energy < best.energy:
            best = result
        if result.stopped_by:
            stopped_by = "time budget"
            break
        if best.energy < REACHED or used >= iterations:
            break
        if budget.left() <= 0:
            stopped_by = "time budget"
            break
    best.trace, best.seconds, best.stopped_by = trace, budget.elapsed(), stopped_by
    name = (f"IPOPT ({best.iterations} iterations, {best.status}; best of {count} "
            f"start{'s' * (count != 1)}{f'; build {1e3 * build:.0f} ms' if build else ''})")
    run = run_of(best, problem, z0, name)
    run.build_seconds = build
    return run


def race(rig, targets, iterations: int = 100, budget_s: float = BUDGET_S, progress=None):
    """The four solvers from the rest pose to ``targets`` (k, 3), in turn.

    ``progress(text)`` (optional) is told which solver runs and for how many
    seconds so far. Returns the list of four Runs, in ``SOLVER_NAMES`` order;
    each has ``prepared_seconds``, the time spent building the problems
    ahead (0.0x s when kept from an earlier race on the rig).
    """
    if progress is not None:
        progress(f"preparing the solvers for {html.escape(rig.name)} (once per rig) …")
    began = time.perf_counter()
    problem = CompiledIKProblem(rig.skeleton, rig.ik_constraints, targets)
    ipopt_solver(problem.skeleton, problem.b)          # built ahead: see the module docstring
    prepared_s = time.perf_counter() - began
    z0 = np.zeros(3 * len(rig.skeleton))
    runs = []
    for number, name in enumerate(SOLVER_NAMES, start=1):
        said = f"racing: {name} ({number} of {len(SOLVER_NAMES)})"
        report = None
        if progress is not None:
            progress(f"{said}: 0.0 s of {budget_s:.1f} s …")

            def report(elapsed, said=said):
                progress(f"{said}: {elapsed:.1f} s of {budget_s:.1f} s …")
        runs.append(run_solver(name, problem, iterations, z0, budget_s, progress=report))
    for run in runs:
        run.prepared_seconds = prepared_s
    return runs


def race_table(runs) -> str:
    """An HTML table of the runs: final energy, first iteration below
    ``CONVERGED`` ("-": never), iterations run, wall time and why it stopped."""
    rows = []
    for run in runs:
        reached = iterations_to(run, CONVERGED)     # IPOPT counts its own iterations
        ran = len(run.ipopt_energies or run.energies) - 1
        why = getattr(run, "stopped_by", "")
        rows.append(f"<tr><td>{html.escape(run.solver)}</td><td>{run.energy:.4g}</td>"
                    f"<td>{'-' if reached is None else reached}</td><td>{ran}</td>"
                    f"<td>{1e3 * getattr(run, 'wall_seconds', run.seconds[-1]):.1f}</td>"
                    f"<td>{html.escape(why)}</td></tr>")
    return ("<table><tr><th>solver</th><th>energy E</th>"
            f"<th>iterations to E &lt; {CONVERGED:g}</th><th>iterations</th><th>ms</th>"
            "<th>stopped by</th></tr>" + "".join(rows) + "</table>")


def verdict(runs) -> str:
    """'' when some run reached ``CONVERGED``, else "out of reach: best E = …" with why."""
    best = min(runs, key=lambda run: run.energy)
    if best.energy < CONVERGED:
        return ""
    return (f"<p class='kin-out-of-reach'><b>out of reach: best E = {best.energy:.4g}</b> "
            f"({html.escape(best.solver.split(' (')[0])}). No solver brings every effector onto its "
            "target: the bones are too short or the joint limits stop them. E is the sum of the "
            "squared distances still left.</p>")


def race_svg(runs, title: str, budget_s: float | None = None) -> str:
    """The two energy curves as an SVG element (text), ``PLOT_SIZE`` pixels as shown.

    The figure is drawn at that size and ``PLOT_DPI`` with text ``PLOT_FONT_PX``
    high, and the SVG's own style fixes its shown width to it (narrower only
    where the page is: ``max-width: 100%``), so the text is that high on screen.
    """
    from matplotlib.figure import Figure

    width, height = PLOT_SIZE
    figure = Figure(figsize=(width / PLOT_DPI, height / PLOT_DPI), dpi=PLOT_DPI)
    race_figure(runs, title, figure=figure, font_px=PLOT_FONT_PX, budget_s=budget_s)
    svg = io.StringIO()
    figure.savefig(svg, format="svg")
    text = svg.getvalue()
    text = text[text.index("<svg"):]         # no XML prolog inside HTML
    return text.replace("<svg ", f'<svg style="width: {width}px; max-width: 100%; height: auto" ', 1)


def race_tab(rig, current_targets, iterations: int = 100, budget_s: float = BUDGET_S):
    """A button that races the four IK solvers to ``current_targets()``.

    Parameters
    ----------
    rig : kinlib.Rig
        With IK effectors (``rig.ik_constraints``; see ``ik_tab.effectors_for``).
    current_targets : callable, ``current_targets() -> (k, 3)``
        Where the effectors should go (the IK tab's targets when the button
        is pressed).
    iterations : int
        Iterations of each solver, restarts included (changeable in the tab).
    budget_s : float
        Seconds each solver may take (changeable in the tab).

    Returns
    -------
    ipywidgets.HBox
        The result beside the controls. With ``.button``, ``.iterations``
        (IntSlider), ``.budget`` (FloatSlider, seconds), ``.progress`` (HTML),
        ``.table`` (HTML), ``.plot`` (HTML with the SVG curves), ``.result``
        (the box holding table and plot, hidden until the first race),
        ``.runs`` (the last race's list of ``solvers.Run``, [] before) and
        ``.race()`` (what the button does).
    """
    effectors = np.asarray(rig.ik_constraints).reshape(-1)
    button = widgets.Button(description="Race", icon="flag-checkered", button_style="primary",
                            disabled=len(effectors) == 0,
                            tooltip="the four solvers from the rest pose to the IK tab's targets")
    button.add_class("kin-race")
    steps = widgets.IntSlider(value=iterations, min=1, max=500, description="iterations",
                              style={"description_width": "6em"}, layout=widgets.Layout(width="100%"))
    budget = widgets.FloatSlider(value=budget_s, min=0.2, max=10.0, step=0.2,
                                 description="seconds", readout_format=".1f",
                                 style={"description_width": "6em"},
                                 layout=widgets.Layout(width="100%"),
                                 tooltip="wall time each solver may take")
    note = widgets.HTML(f"{html.escape(rig.name)}: from the rest pose to the targets of the IK tab "
                        "(move them there first). Each solver gets the iterations (restarts "
                        "included) and the seconds set here.")
    note.add_class("kin-race-note")
    progress = widgets.HTML()
    progress.add_class("kin-race-progress")
    table, plot = widgets.HTML(), widgets.HTML()
    plot.add_class("kin-race-plot")
    result = widgets.VBox([table, plot], layout=widgets.Layout(display="none"))
    result.add_class("kin-race-result")

    def run(_button=None):
        targets = np.asarray(current_targets(), dtype=float)
        button.disabled, button.description = True, "racing…"
        started = time.perf_counter()
        try:
            runs = race(rig, targets, steps.value, budget.value,
                        progress=lambda text: setattr(progress, "value", text))
        finally:
            button.disabled, button.description = False, "Race"
        tab.runs = runs
        table.value = race_table(runs) + verdict(runs)
        if runs[0].energies[0] < CONVERGED:
            table.value += ("<p>The targets are where the rest pose already puts the effectors:"
                            " move them in the IK tab for a real race.</p>")
        table.value += (f"<p class='kin-race-prepared'>Built before the race, once per rig: the "
                        f"compiled problems ({runs[0].prepared_seconds:.2f} s, in no solver's "
                        "budget).</p>")
        plot.value = race_svg(runs, f"{rig.name}: from the rest pose to the targets", budget.value)
        result.layout.display = None
        progress.value = f"race done in {time.perf_counter() - started:.1f} s"
        return runs

    button.on_click(run)
    tab = beside(result, [note, button, steps, budget, progress])
    tab.button, tab.iterations, tab.budget, tab.table, tab.plot = button, steps, budget, table, plot
    tab.result, tab.progress, tab.runs, tab.race = result, progress, [], run
    return tab
