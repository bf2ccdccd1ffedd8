"""race_tab: projected gradient descent, Gauss-Newton, Levenberg-Marquardt
and IPOPT raced from the rest pose to the current IK targets.

The race itself is ``autograder.solvers.compare_solvers``; this tab adds the
button, the table (HTML) and the two energy curves (energy against
iteration and against wall time, drawn by matplotlib into a PNG shown by an
ipywidgets.Image, so it shows the same under any matplotlib backend).
"""
from __future__ import annotations

import contextlib
import html
import io

import ipywidgets as widgets
import numpy as np

from ..solvers import compare_solvers, iterations_to, race_figure

CONVERGED = 1e-10
"""Energy below which a run counts as having reached the target."""


def race_table(runs) -> str:
    """An HTML table of the runs: final energy, first iteration below
    ``CONVERGED`` ("-": never), wall time."""
    rows = []
    for run in runs:
        reached = iterations_to(run, CONVERGED)     # IPOPT counts its own iterations
        rows.append(f"<tr><td>{html.escape(run.solver)}</td><td>{run.energy:.4g}</td>"
                    f"<td>{'-' if reached is None else reached}</td>"
                    f"<td>{1e3 * run.seconds[-1]:.1f}</td></tr>")
    return ("<table><tr><th>solver</th><th>energy E</th>"
            f"<th>iterations to E &lt; {CONVERGED:g}</th><th>ms</th></tr>" + "".join(rows) + "</table>")


def race_tab(rig, current_targets, iterations: int = 100):
    """A button that races the four IK solvers to ``current_targets()``.

    Parameters
    ----------
    rig : kinlib.Rig
    current_targets : callable, ``current_targets() -> (k, 3)``
        Where the effectors should go (the IK tab's targets when the button
        is pressed).
    iterations : int
        Iterations of each iterative solver (changeable in the tab).

    Returns
    -------
    ipywidgets.VBox
        With ``.button``, ``.iterations`` (IntSlider), ``.table`` (HTML),
        ``.plot`` (Image with the curves), ``.result`` (the box holding
        table and plot, hidden until the first race), ``.runs`` (the last race's
        list of ``solvers.Run``, [] before) and ``.race()`` (what the button does).
    """
    effectors = np.asarray(rig.ik_constraints).reshape(-1)
    button = widgets.Button(description="Race", icon="flag-checkered", button_style="primary",
                            disabled=len(effectors) == 0,
                            tooltip="the four solvers from the rest pose to the IK tab's targets")
    button.add_class("kin-race")
    steps = widgets.IntSlider(value=iterations, min=1, max=500, description="iterations")
    note = widgets.HTML("From the rest pose to the targets of the IK tab (move them there first)."
                        if len(effectors) else
                        "this rig has no IK effectors (rig.ik_constraints is empty): nothing to race")
    table, plot = widgets.HTML(), widgets.Image(format="png")
    result = widgets.VBox([table, plot], layout=widgets.Layout(display="none"))
    result.add_class("kin-race-result")

    def race(_button=None):
        targets = np.asarray(current_targets(), dtype=float)
        button.disabled, button.description = True, "racing…"
        try:
            with contextlib.redirect_stdout(io.StringIO()):    # we show our own table
                runs = compare_solvers(rig, targets, iterations=steps.value,
                                       z0=np.zeros(3 * len(rig.skeleton)), plot=False)
        finally:
            button.disabled, button.description = False, "Race"
        tab.runs = runs
        table.value = race_table(runs)
        if runs[0].energies[0] < CONVERGED:
            table.value += ("<p>The targets are where the rest pose already puts the effectors:"
                            " move them in the IK tab for a real race.</p>")
        png = io.BytesIO()
        race_figure(runs, f"{rig.name}: from the rest pose to the targets").savefig(png, format="png",
                                                                                    dpi=90)
        plot.value = png.getvalue()
        result.layout.display = None
        return runs

    button.on_click(race)
    tab = widgets.VBox([note, widgets.HBox([button, steps]), result])
    tab.button, tab.iterations, tab.table, tab.plot, tab.result = button, steps, table, plot, result
    tab.runs, tab.race = [], race
    return tab
