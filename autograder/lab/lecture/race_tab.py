"""race_tab: projected gradient descent, Gauss-Newton, Levenberg-Marquardt
and IPOPT raced from the rest pose to the current IK targets, in seconds.

The race is ``race(rig, targets, iterations, budget_s)``: each solver gets at
most ``iterations`` iterations in all (Levenberg-Marquardt's and IPOPT's
restarts included: the slider means what it says) and ``budget_s`` seconds
of wall time, checked between chunks of iterations (a chunk of projected
gradient descent or Gauss-Newton continues exactly where the last stopped:
both carry no state from one iteration to the next; a Levenberg-Marquardt
start or an IPOPT start is never cut). The iterative solvers run on
``CompiledIKProblem`` (CasADi-compiled residual and Jacobian, same values to
rounding); ``run_solver`` is the one call of the solvers here, so another
solver can be put in at one place.

When no solver brings the energy below ``CONVERGED`` the tab says "out of
reach: best E = …". The curves (energy against iteration and against wall
time) are an SVG, so they are sharp at whatever size the page gives them.
"""
from __future__ import annotations

import html
import io
import time

import ipywidgets as widgets
import numpy as np

from ..compiled_ik import CompiledIKProblem
from ..exact_ik import solve_exact_ik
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
"""Iterations of projected gradient descent and Gauss-Newton between looks at the clock."""
SOLVER_NAMES = ("projected gradient descent", "Gauss-Newton", "Levenberg-Marquardt", "IPOPT")


def _append(total: Run | None, part: Run, best_so_far: bool = False) -> Run:
    """``part`` continued after ``total`` (its start dropped, its times shifted); with
    ``best_so_far`` the energies are the best reached so far (several starts)."""
    if total is None:
        return part
    offset = total.seconds[-1]
    energies = part.energies[1:]
    if best_so_far:
        energies = list(np.minimum(energies, total.energy))
        if part.energy < total.energy:
            total.angles = part.angles
    else:
        total.angles = part.angles
    total.energies += list(energies)
    total.seconds += [offset + s for s in part.seconds[1:]]
    return total


def run_solver(name: str, problem, iterations: int, z0, budget_s: float, seed: int = 0) -> Run:
    """One solver of the race on ``problem`` from ``z0``: at most ``iterations``
    iterations in all and about ``budget_s`` seconds (see the module docstring).

    Returns a ``solvers.Run``; ``run.stopped_by`` is "" or "time budget".
    """
    deadline = time.perf_counter() + budget_s
    total, stopped_by = None, ""
    if name in ("projected gradient descent", "Gauss-Newton"):
        method = gradient_descent if name == "projected gradient descent" else gauss_newton
        z, left = np.asarray(z0, dtype=float), iterations
        while left > 0:
            part = method(problem, min(CHUNK, left), z)
            total = _append(total, part)
            done = len(part.energies) - 1
            left -= done
            z = part.angles
            if done < min(CHUNK, left + done):      # stopped early: converged or stalled
                break
            if left > 0 and time.perf_counter() > deadline:
                stopped_by = "time budget"
                break
    elif name == "Levenberg-Marquardt":
        left = iterations
        for z_start in random_starts(problem, z0, STARTS, seed):
            part = levenberg_marquardt(problem, left, z_start)
            total = _append(total, part, best_so_far=True)
            left -= len(part.energies) - 1
            if total.energy < REACHED or left <= 0:
                break
            if time.perf_counter() > deadline:
                stopped_by = "time budget"
                break
        total.solver = name
    elif name == "IPOPT":
        total = _ipopt(problem, z0, iterations, deadline, seed)
        stopped_by = total.stopped_by
    else:
        raise ValueError(f"run_solver: name must be one of {SOLVER_NAMES}, got {name!r}")
    total.stopped_by = stopped_by
    return total


def _ipopt(problem, z0, iterations, deadline, seed) -> Run:
    """IPOPT from the same starts as Levenberg-Marquardt, one start at a time, best kept."""
    begin = time.perf_counter()
    best, used, count, stopped_by = None, 0, 0, ""
    for guess in random_starts(problem, z0, STARTS, seed):
        result = solve_exact_ik(problem.skeleton, problem.b, problem.targets, z0=guess)
        used, count = used + result.iterations, count + 1
        if best is None or result.energy < best.energy:
            best = result
        if best.energy < REACHED or used >= iterations:
            break
        if time.perf_counter() > deadline:
            stopped_by = "time budget"
            break
    run = Run(f"IPOPT ({best.iterations} iterations, {best.status}; best of {count} "
              f"start{'s' * (count != 1)})", best.angles)
    run.energies = [problem.energy(problem.project(z0)), best.energy]
    run.seconds = [0.0, time.perf_counter() - begin]
    run.ipopt_energies = best.objective
    run.stopped_by = stopped_by
    return run


def race(rig, targets, iterations: int = 100, budget_s: float = BUDGET_S, progress=None):
    """The four solvers from the rest pose to ``targets`` (k, 3), in turn.

    ``progress(text)`` (optional) is told which solver runs. Returns the list
    of four Runs, in ``SOLVER_NAMES`` order.
    """
    problem = CompiledIKProblem(rig.skeleton, rig.ik_constraints, targets)
    z0 = np.zeros(3 * len(rig.skeleton))
    runs = []
    for number, name in enumerate(SOLVER_NAMES, start=1):
        if progress is not None:
            progress(f"racing: {name} ({number} of {len(SOLVER_NAMES)}) …")
        runs.append(run_solver(name, problem, iterations, z0, budget_s))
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
                    f"<td>{1e3 * run.seconds[-1]:.1f}</td><td>{html.escape(why)}</td></tr>")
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


def race_svg(runs, title: str) -> str:
    """The two energy curves as an SVG document (text)."""
    from matplotlib.figure import Figure

    figure = race_figure(runs, title, figure=Figure(figsize=(10, 3.6)))
    svg = io.StringIO()
    figure.savefig(svg, format="svg")
    text = svg.getvalue()
    return text[text.index("<svg"):]         # no XML prolog inside HTML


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
        plot.value = race_svg(runs, f"{rig.name}: from the rest pose to the targets")
        result.layout.display = None
        progress.value = f"race done in {time.perf_counter() - started:.1f} s"
        return runs

    button.on_click(run)
    tab = beside(result, [note, button, steps, budget, progress])
    tab.button, tab.iterations, tab.budget, tab.table, tab.plot = button, steps, budget, table, plot
    tab.result, tab.progress, tab.runs, tab.race = result, progress, [], run
    return tab
