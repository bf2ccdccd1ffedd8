"""The Race tab keeps its time budgets, says how long the running solver has run,
and draws curves that are readable on a projector.

The hard problem: the tentacle (24 bones) with its effector far out of reach
and 500 iterations per solver, which takes projected gradient descent about
0.3-0.6 s and IPOPT's eight starts about 0.7-1.8 s here. With a budget of
``TINY_S`` those two and Gauss-Newton cannot finish, so they must say
"time budget"; what is asserted of the clock is only that no solver ran
longer than its budget plus ``SLACK_S``. The slack is generous on purpose
(2 busy cores, other test runs beside this one): it is the last iteration
running at the deadline (one IPOPT iteration or one chunk step of gradient
descent, a few ms) plus the scheduler. The measured overruns are in
``make bench`` (tests/benchmarks/bench_lecture_page.py, race rows).
"""
from __future__ import annotations

import importlib
import re

import numpy as np
import pytest

import kinlib
from autograder.lab.exact_ik import ipopt_solver, solve_exact_ik
from autograder.lab.lecture.ik_tab import effectors_for

race_tab = importlib.import_module("autograder.lab.lecture.race_tab")   # the package exports a function

TINY_S = 0.02
"""A budget far below what the hard problem needs (seconds)."""
SLACK_S = 0.5
"""The most a solver may run beyond its budget in these tests (see the module docstring)."""
ITERATIONS = 500


@pytest.fixture(scope="module")
def tentacle():
    kinlib.workbook.use(importlib.import_module("autograder.reference"))
    return effectors_for(kinlib.bundled_rig("tentacle"))[0]


@pytest.fixture(scope="module")
def far(tentacle):
    return np.full((len(tentacle.ik_constraints), 3), 9.0)


@pytest.fixture(scope="module")
def tiny_race(tentacle, far):
    """The four runs of a race with budget TINY_S and the progress lines it showed."""
    shown = []
    runs = race_tab.race(tentacle, far, iterations=ITERATIONS, budget_s=TINY_S, progress=shown.append)
    return runs, shown


def test_every_solver_stops_within_its_budget_plus_the_slack(tiny_race):
    runs, _ = tiny_race
    for run in runs:
        print(f"{run.solver}: {1e3 * run.wall_seconds:.1f} ms, {run.stopped_by or 'finished'}")
        assert run.wall_seconds <= TINY_S + SLACK_S, run.solver
        assert run.seconds[-1] <= run.wall_seconds + 1e-9, f"{run.solver}: a point after the end"


def test_solvers_that_need_more_time_stop_by_the_time_budget(tiny_race):
    runs, _ = tiny_race
    by_name = {run.solver.split(" (")[0]: run for run in runs}
    # Gradient descent and IPOPT need 5-10x the budget here; compiled Gauss-Newton needs
    # about the budget itself (20 ms for its 500 iterations on a quiet machine), so it may
    # finish first: then it must have run all its iterations within the budget.
    for name in ("projected gradient descent", "Gauss-Newton", "IPOPT"):
        run = by_name[name]
        iterations = len(run.ipopt_energies or run.energies) - 1
        if name == "Gauss-Newton" and run.stopped_by != "time budget":
            assert run.wall_seconds <= TINY_S + SLACK_S, name
            continue
        assert run.stopped_by == "time budget", f"{name}: {run.stopped_by!r}"
        assert iterations < ITERATIONS, f"{name} ran all its iterations in {TINY_S} s"


def test_a_stopped_solver_still_returns_its_best_so_far(tiny_race):
    runs, _ = tiny_race
    for run in runs:
        assert np.all(np.diff(run.energies) <= 1e-9 * max(run.energies)), run.solver
        assert run.energy <= run.energies[0]


def test_progress_shows_the_elapsed_seconds_of_the_running_solver(tiny_race):
    _, shown = tiny_race
    for number, name in enumerate(race_tab.SOLVER_NAMES, start=1):
        pattern = rf"^racing: {re.escape(name)} \({number} of 4\): \d+\.\d s of {TINY_S:.1f} s"
        assert any(re.match(pattern, text) for text in shown), f"no elapsed seconds for {name}"


def test_ipopt_is_built_once_per_rig_before_the_race(tiny_race, tentacle):
    _, built_now = ipopt_solver(tentacle.skeleton, np.asarray(tentacle.ik_constraints))
    assert not built_now, "the race did not keep IPOPT's problem for the next race"


def test_ipopt_stops_at_max_seconds_with_the_best_start_so_far(tentacle, far):
    b = np.asarray(tentacle.ik_constraints)
    free = solve_exact_ik(tentacle.skeleton, b, far, starts=8)
    stopped = solve_exact_ik(tentacle.skeleton, b, far, starts=8, max_seconds=TINY_S)
    print(f"no budget: {free.seconds:.3f} s, {free.starts_run} starts; "
          f"{TINY_S} s: {stopped.seconds:.3f} s, {stopped.starts_run} starts, {stopped.status}")
    assert free.stopped_by == "" and free.starts_run == 8
    assert stopped.stopped_by == "time budget" and stopped.starts_run < 8
    assert stopped.seconds <= TINY_S + SLACK_S
    assert np.all(np.isfinite(stopped.angles)) and stopped.energy >= free.energy - 1e-9


def test_ipopt_rejects_a_budget_that_is_not_positive(tentacle, far):
    with pytest.raises(ValueError, match="max_seconds"):
        solve_exact_ik(tentacle.skeleton, tentacle.ik_constraints, far, max_seconds=0)


def test_race_plot_has_a_logarithmic_time_axis(tiny_race):
    from matplotlib.figure import Figure

    from autograder.lab.race import race_figure

    runs, _ = tiny_race
    by_iteration, by_time = race_figure(runs, "t", figure=Figure()).axes
    assert by_time.get_xscale() == "log" and by_time.get_yscale() == "log"
    assert len(by_time.get_lines()) == 4, "one line per solver against wall time"
    assert all(len(line.get_xdata()) >= 1 for line in by_time.get_lines())


def test_race_plot_text_is_at_least_20_px_as_shown(tiny_race):
    """Drawn at PLOT_SIZE pixels and PLOT_DPI (as the page shows it), every text's box is
    at least PLOT_FONT_PX >= 20 pixels high; the SVG fixes its shown width to PLOT_SIZE."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.text import Text

    from autograder.lab.race import race_figure

    runs, _ = tiny_race
    width, height = race_tab.PLOT_SIZE
    figure = Figure(figsize=(width / race_tab.PLOT_DPI, height / race_tab.PLOT_DPI), dpi=race_tab.PLOT_DPI)
    race_figure(runs, "tentacle", figure=figure, font_px=race_tab.PLOT_FONT_PX, budget_s=TINY_S)
    canvas = FigureCanvasAgg(figure)
    canvas.draw()
    assert (canvas.get_width_height()) == (width, height)
    renderer = canvas.get_renderer()
    texts = [t for t in figure.findobj(Text) if t.get_visible() and t.get_text().strip()]
    assert len(texts) >= 10
    heights = {t.get_text(): t.get_window_extent(renderer).height for t in texts}
    print(f"text heights {min(heights.values()):.1f} .. {max(heights.values()):.1f} px")
    assert race_tab.PLOT_FONT_PX >= 20
    assert min(heights.values()) >= race_tab.PLOT_FONT_PX, min(heights, key=heights.get)
    svg = race_tab.race_svg(runs, "tentacle", TINY_S)
    assert svg.startswith(f'<svg style="width: {width}px; max-width: 100%; height: auto"')
    assert f'width="{width * 72 / 96:g}pt"' in svg
