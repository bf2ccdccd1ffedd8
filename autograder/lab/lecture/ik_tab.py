"""ik_tab: press on an IK target and drag it; the pose follows, solved in the background.

``ik_tab(rig, *, solver=DEFAULT_SOLVER, iterations=DEFAULT_ITERATIONS, ...)``
builds the tab on kinlib's ``RigView`` and ``IKTargets`` (``press_to_drag``:
a press on a blue ring drags it, elsewhere turns the camera). For the newest
target only, ``iterations`` iterations of Levenberg-Marquardt (default),
Gauss-Newton or projected gradient descent (``autograder.lab.solvers``) run
in a worker thread from the pose shown, on
``autograder.lab.compiled_ik.CompiledIKProblem``; ``solve_move`` is the one
call of a solver. A status line gives the distance still to go. A rig
without IK effectors gets its leaf bones' tips (``effectors_for``).

Design notes: docs/internals.md, section autograder/lab/lecture/ik_tab.py.
"""
from __future__ import annotations

import copy
import threading
import time

import ipywidgets as widgets
import numpy as np

from kinlib.bone import children
from kinlib.views import IKTargets, RigView

from .. import native
from ..compiled_ik import CompiledIKProblem
from ..solvers import REACHED, IKProblem, gauss_newton, gradient_descent, levenberg_marquardt
from .latest_only import LatestOnly
from .style import beside

# Gauss-Newton and Levenberg-Marquardt run compiled (autograder.lab.native: the same
# iterates in one call) where a compiler is there, else as the Python solvers.
SOLVERS = {"Levenberg-Marquardt": native.levenberg_marquardt if native.available() else levenberg_marquardt,
           "Gauss-Newton": native.gauss_newton if native.available() else gauss_newton,
           "projected gradient descent": gradient_descent}
DEFAULT_SOLVER = "Levenberg-Marquardt"
DEFAULT_ITERATIONS = 3
DRAW_INTERVAL_S = 0.15
FOLLOW_UP_S = 0.15
HINT = ("press on a blue ring (a target) and drag it; its orange dot follows; press anywhere "
        "else to turn the camera")


def status_text(distance: float, energy: float, solver: str, iterations: int, ms: float) -> str:
    """The status line; it starts with "distance <number>" (browser tests read it)."""
    return (f"distance {distance:.5f} (largest effector-to-target) · energy E = {energy:.3e}"
            f" · {solver}, {iterations} iteration{'s' * (iterations != 1)} in {ms:.0f} ms")


def effectors_for(rig):
    """The rig to drag (its ``ik_constraints`` the effectors) and a note for the page.

    A rig with effectors is returned as it is (note ''). One without gets a
    shallow copy whose effectors are its leaf bones (bones without children),
    with a note saying so.
    """
    if np.asarray(rig.ik_constraints).size:
        return rig, ""
    kids = children(rig.skeleton)
    leaves = [i for i in range(len(rig.skeleton)) if not kids[i]]
    with_effectors = copy.copy(rig)
    with_effectors.ik_constraints = np.asarray(leaves, dtype=np.int64)
    return with_effectors, (f"This rig names no IK effectors (its file has no ik_constraints), so "
                            f"the tip of every last bone of a chain is one here: bone"
                            f"{'s' * (len(leaves) != 1)} {', '.join(map(str, leaves))}.")


def rest_pose(rig) -> np.ndarray:
    """The IK tab's first pose of ``rig`` (with its effectors, ``effectors_for``): the
    angles (3m,) nearest 0 within the joint limits."""
    m, effectors = len(rig.skeleton), np.asarray(rig.ik_constraints, dtype=int).reshape(-1)
    return IKProblem(rig.skeleton, effectors, np.zeros(3 * len(effectors))).project(np.zeros(3 * m))


def rest_targets(rig) -> np.ndarray:
    """Where the IK tab's targets start (k, 3): ``rig``'s effectors in ``rest_pose``
    (what the race takes while the IK tab was never shown)."""
    from autograder import reference
    posed = reference.copy_skeleton_at(rig.skeleton, rest_pose(rig))
    return reference.transformed_tips(posed, np.asarray(rig.ik_constraints)).reshape(-1, 3)


def solve_move(problem, solver: str, iterations: int, angles):
    """One drag update: ``iterations`` of ``SOLVERS[solver]`` on ``problem`` from ``angles``.

    Returns a ``solvers.Run`` (``.angles``, ``.energy``). The one place the
    drag calls a solver.
    """
    return SOLVERS[solver](problem, iterations, angles)


def _controls(solver: str, iterations: int, note_text: str):
    """The tab's ``(solver menu, iterations slider, status line, note)`` widgets, in that order."""
    solver_menu = widgets.Dropdown(options=list(SOLVERS), value=solver, description="solver",
                                   style={"description_width": "5em"},
                                   layout=widgets.Layout(width="100%"))
    steps = widgets.IntSlider(value=iterations, min=1, max=50, description="iterations",
                              style={"description_width": "5em"},
                              tooltip="solver iterations for each new target",
                              layout=widgets.Layout(width="100%"))
    status = widgets.HTML()
    status.add_class("kin-ik-status")
    note = widgets.HTML(note_text)
    return solver_menu, steps, status, note


def _solve_and_catch_up(problem, solver_menu, steps, angles, start: float, resting):
    """``(run, rounds)``: one ``solve_move`` from ``angles``, more while ``resting()`` and it helps."""
    run = solve_move(problem, solver_menu.value, steps.value, angles)
    rounds = 1
    while (resting() and run.energy > REACHED
           and time.perf_counter() - start < FOLLOW_UP_S):   # the mouse rests: catch up
        more = solve_move(problem, solver_menu.value, steps.value, run.angles)
        if not more.energy < run.energy:
            break
        improved, run, rounds = more.energy < 0.99 * run.energy, more, rounds + 1
        if not improved:
            break
    return run, rounds


def ik_tab(rig, *, solver: str = DEFAULT_SOLVER, iterations: int = DEFAULT_ITERATIONS,
           background: bool = True, **view_options):
    """A RigView with IK targets to press on and drag, the pose solved for the newest one.

    Parameters
    ----------
    rig : kinlib.Rig
        Its ``ik_constraints`` are the effectors (none: its leaf bones, see
        ``effectors_for``).
    solver : str
        A key of ``SOLVERS``: the solver run for each target (changeable in the tab).
    iterations : int
        Iterations per target (changeable in the tab).
    background : bool, default True
        Solve in a worker thread, newest target only (see the module
        docstring); False solves every move before returning (tests).
    **view_options
        Passed to ``RigView``.

    Returns
    -------
    ipywidgets.HBox
        The view beside its controls (``style.beside``). With ``.view``
        (RigView), ``.targets`` (IKTargets), ``.solver``
        (Dropdown), ``.iterations`` (IntSlider), ``.status`` (HTML),
        ``.note`` (HTML: effectors chosen for the rig, or ''), ``.rig`` (the rig
        with its effectors), ``.angles`` (the (3m,) pose shown, degrees) and
        ``.settle(timeout=None)`` (wait until the newest target is solved and
        drawn). The pose starts at rest (all angles 0, clamped to the limits)
        and the targets at its effectors.
    """
    if solver not in SOLVERS:
        raise ValueError(f"ik_tab: solver must be one of {tuple(SOLVERS)}, got {solver!r}")
    rig, note_text = effectors_for(rig)
    view = RigView(rig, **view_options)
    view.widget.add_class("kin-view")
    effectors = np.asarray(rig.ik_constraints, dtype=int).reshape(-1)
    rest = rest_pose(rig)
    solver_menu, steps, status, note = _controls(solver, iterations, note_text)
    drawing = threading.Lock()        # one solve-and-draw at a time (worker or slider)
    last_draw = [0.0]

    def solve(targets):
        with drawing:
            problem = CompiledIKProblem(rig.skeleton, effectors, targets)
            start = time.perf_counter()
            run, rounds = _solve_and_catch_up(problem, solver_menu, steps, tab.angles, start,
                                              lambda: background and not worker.pending)
            ms = 1e3 * (time.perf_counter() - start)
            tab.angles = run.angles
            if background and not view.draws_in_browser:   # no faster than pythreejs can draw
                time.sleep(max(0.0, last_draw[0] + DRAW_INTERVAL_S - time.perf_counter()))
            view.show_pose(run.angles)
            last_draw[0] = time.perf_counter()
            gap = np.linalg.norm(view.effectors - np.asarray(targets).reshape(-1, 3), axis=1)
            status.value = status_text(float(gap.max(initial=0.0)), run.energy, solver_menu.value,
                                       rounds * steps.value, ms)

    def failed(text):
        status.value = f"<pre>the solver failed:\n{text}</pre>"

    worker = LatestOnly(solve, on_error=failed)
    view.show_pose(rest)
    targets = IKTargets(rig, view, on_move=worker.submit if background else solve,
                        press_to_drag=True)
    status.value = "distance 0.00000 · " + HINT
    tab = beside(view.widget, [note, status, solver_menu, steps, targets.widget])
    tab.view, tab.targets, tab.solver, tab.iterations, tab.status = (view, targets, solver_menu,
                                                                    steps, status)
    tab.note, tab.rig, tab.angles = note, rig, rest

    def settle(timeout=None):
        return worker.wait(timeout)

    tab.settle = settle
    return tab
