"""ik_tab: drag IK targets; every move runs a few warm-started solver iterations.

The view and the targets are kinlib's (``RigView``, ``IKTargets``: sliders,
and "drag" = a Picker on mouse moves over an invisible plane through the
chosen target that faces the camera, orbit controls off while dragging).
This tab adds the solver: on every move, ``iterations`` iterations of
Levenberg-Marquardt (default), Gauss-Newton or projected gradient descent
from ``autograder.solvers``, starting from the pose shown (warm start), and
a status line with the distance still to go.

The solvers run on ``autograder.compiled_ik.CompiledIKProblem``: the
IKProblem with its residual and Jacobian compiled by CasADi once per rig
(same values to rounding), which roughly halves the cost of a move.

Why Levenberg-Marquardt by default: three of its iterations per move follow
the mouse on the hand at well over 20 updates per second (see
tests/benchmarks/bench_lecture.py), and, unlike projected gradient descent,
they close most of the gap within those three.
"""
from __future__ import annotations

import time

import ipywidgets as widgets
import numpy as np

from kinlib.views import IKTargets, RigView

from ..compiled_ik import CompiledIKProblem
from ..solvers import IKProblem, gauss_newton, gradient_descent, levenberg_marquardt

SOLVERS = {"Levenberg-Marquardt": levenberg_marquardt, "Gauss-Newton": gauss_newton,
           "projected gradient descent": gradient_descent}
DEFAULT_SOLVER = "Levenberg-Marquardt"
DEFAULT_ITERATIONS = 3


def status_text(distance: float, energy: float, solver: str, iterations: int, ms: float) -> str:
    """The status line; it starts with "distance <number>" (browser tests read it)."""
    return (f"distance {distance:.5f} (largest effector-to-target) · energy E = {energy:.3e}"
            f" · {solver}, {iterations} iteration{'s' * (iterations != 1)} in {ms:.0f} ms")


def ik_tab(rig, *, solver: str = DEFAULT_SOLVER, iterations: int = DEFAULT_ITERATIONS,
           **view_options):
    """A RigView with draggable IK targets, solved on every move.

    Parameters
    ----------
    rig : kinlib.Rig
        Its ``ik_constraints`` are the effectors (none: the tab says so).
    solver : str
        A key of ``SOLVERS``: the solver run on every move (changeable in the tab).
    iterations : int
        Iterations per move (changeable in the tab).
    **view_options
        Passed to ``RigView``.

    Returns
    -------
    ipywidgets.VBox
        With ``.view`` (RigView), ``.targets`` (IKTargets), ``.solver``
        (Dropdown), ``.iterations`` (IntSlider), ``.status`` (HTML) and
        ``.angles`` (the (3m,) pose shown, degrees; updated on every move).
        The pose starts at rest (all angles 0, clamped to the limits) and the
        targets at its effectors.
    """
    if solver not in SOLVERS:
        raise ValueError(f"ik_tab: solver must be one of {tuple(SOLVERS)}, got {solver!r}")
    view = RigView(rig, **view_options)
    view.widget.add_class("kin-view")
    m, effectors = len(rig.skeleton), np.asarray(rig.ik_constraints, dtype=int).reshape(-1)
    rest = IKProblem(rig.skeleton, effectors, np.zeros(3 * len(effectors))).project(np.zeros(3 * m))
    solver_menu = widgets.Dropdown(options=list(SOLVERS), value=solver, description="solver",
                                   layout=widgets.Layout(width="24em"))
    steps = widgets.IntSlider(value=iterations, min=1, max=50, description="iterations",
                              tooltip="solver iterations per move of a target")
    status = widgets.HTML()
    status.add_class("kin-ik-status")

    def solve(targets):
        # The same problem as solvers.IKProblem (equal to rounding), its residual and
        # Jacobian compiled by CasADi once per rig: about twice as many moves per second.
        problem = CompiledIKProblem(rig.skeleton, effectors, targets)
        start = time.perf_counter()
        run = SOLVERS[solver_menu.value](problem, steps.value, tab.angles)
        ms = 1e3 * (time.perf_counter() - start)
        tab.angles = run.angles
        view.show_pose(run.angles)
        gap = np.linalg.norm(view.effectors - np.asarray(targets).reshape(-1, 3), axis=1)
        status.value = status_text(float(gap.max(initial=0.0)), run.energy, solver_menu.value,
                                   steps.value, ms)

    view.show_pose(rest)
    targets = IKTargets(rig, view, on_move=solve)
    if len(effectors):
        status.value = status_text(0.0, 0.0, solver_menu.value, steps.value, 0.0) + \
            " — switch on “drag” and move the mouse over the picture, or use the sliders"
    solving = [status, widgets.HBox([solver_menu, steps])] if len(effectors) else []
    tab = widgets.VBox([view.widget, *solving, targets.widget])
    tab.view, tab.targets, tab.solver, tab.iterations, tab.status = (view, targets, solver_menu,
                                                                    steps, status)
    tab.angles = rest
    return tab
