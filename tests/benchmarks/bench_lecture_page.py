"""The lecture page as the lecturer meets it: race time per rig (kernel side) and,
in Voila + headless Chromium at 1920x1080, page ready and slider-to-canvas latency.

``measure()`` (imported by bench_lecture.measure) gives the rows: race per
rig, race budgets (each solver within ``BUDGET_SLACK_S`` of its budget),
kernels alive across ``RELOADS`` reloads (target <= 2) and the time until a
closed page's kernel is gone (<= 60 s), page ready (``PAGE_TARGET_S``),
slider-to-canvas (``SLIDER_TARGET_MS``) and the drag in the browser
(kinlib.views.browser_drag). Each row's method is in docs/internals.md.

Needs Chromium (/usr/bin/chromium) and Playwright for the browser rows; they
are reported as not measured without them.

Design notes: docs/internals.md, section tests/benchmarks/bench_lecture_page.py.
"""
from __future__ import annotations

import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path[:0] = [str(REPO), str(REPO / "tests"), str(Path(__file__).resolve().parent)]

from bench_rows import row  # noqa: E402

VIEWPORT = {"width": 1920, "height": 1080}
RACE_TARGET_S = 10.0
BUDGET_SLACK_S = 0.1
"""How far beyond its budget a solver of the race may stop (one iteration, the clock's look)."""
RELOADS = 6
PAGE_TARGET_S = 5.0       # issue 26, on a quiet machine
SLIDER_TARGET_MS = 100.0  # issue 26, on a quiet machine


def reachable_targets(rig, seed=0):
    import numpy as np

    from autograder import reference
    from kinlib.random_skeleton import random_pose
    pose = random_pose(np.random.default_rng(seed), rig.skeleton)
    posed = reference.copy_skeleton_at(rig.skeleton, pose)
    return reference.transformed_tips(posed, np.asarray(rig.ik_constraints)).reshape(-1, 3)


def _effectors(rig):
    """The rig the lecture races (a rig without IK effectors gets its leaf bones)."""
    try:
        from autograder.lab.lecture.ik_tab import effectors_for
    except ImportError:
        return rig
    return effectors_for(rig)[0]


def race_rows() -> list[dict]:
    import contextlib
    import io

    import matplotlib
    matplotlib.use("Agg")
    import autograder.reference
    from autograder.lab.lecture import race_tab
    from autograder.lab.lecture.rig_menu import rig_menu
    from kinlib.workbook import use

    use(autograder.reference)
    rows = []
    entries, _ = rig_menu()
    for entry in entries:
        rig = None if entry.rig is None else _effectors(entry.rig)
        if rig is None or not len(rig.ik_constraints):
            rows.append(row("lecture", f"race: {entry.label}", None, "s",
                            note="no IK effectors or unreadable: not raced"))
            continue
        reachable = reachable_targets(rig)
        far = reachable + 3 * (reachable - reachable.mean(axis=0)) + 0.5   # beyond every bone's reach
        for what, targets in (("a reachable pose (seed 0)", reachable), ("targets out of reach", far)):
            tab = race_tab(rig, lambda: targets)
            wall, cpu = time.perf_counter(), time.process_time()
            with contextlib.redirect_stdout(io.StringIO()):
                runs = tab.race()
            wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
            budget = tab.budget.value
            overrun = max(getattr(run, "wall_seconds", run.seconds[-1]) for run in runs) - budget
            prepared = getattr(runs[0], "prepared_seconds", None)
            rows.append(row("lecture", f"race: {entry.label}, to {what}", wall, "s",
                            target=f"<= {RACE_TARGET_S:g} s", met=wall <= RACE_TARGET_S,
                            note=f"CPU {cpu:.2f} s; iterations slider {tab.iterations.value}; "
                                 f"budget {budget:g} s, largest overrun {1e3 * max(overrun, 0):.0f} ms"
                                 + ("" if prepared is None else
                                    f"; problems built ahead in {prepared:.2f} s")))
    return rows


def race_budget_rows() -> list[dict]:
    """Each solver's wall time against its budget on a problem that needs far more."""
    import contextlib
    import importlib
    import io

    import matplotlib
    matplotlib.use("Agg")
    import numpy as np

    import autograder.reference
    import kinlib
    from autograder.lab.lecture.ik_tab import effectors_for
    from kinlib.workbook import use

    race_tab = importlib.import_module("autograder.lab.lecture.race_tab")   # the package exports a function
    use(autograder.reference)
    rig = effectors_for(kinlib.bundled_rig("tentacle"))[0]
    far = np.full((len(rig.ik_constraints), 3), 9.0)
    rows = []
    for budget in (0.2, 2.0):
        with contextlib.redirect_stdout(io.StringIO()):
            runs = race_tab.race(rig, far, iterations=500, budget_s=budget)
        for run in runs:
            wall = getattr(run, "wall_seconds", run.seconds[-1])
            name = run.solver.split(" (")[0]
            rows.append(row("lecture", f"race budget {budget:g} s, tentacle out of reach: {name}", wall, "s",
                            target=f"<= {budget + BUDGET_SLACK_S:g} s", met=wall <= budget + BUDGET_SLACK_S,
                            note=f"stopped by {getattr(run, 'stopped_by', '') or 'its end'}; "
                                 f"{len(run.ipopt_energies or run.energies) - 1} iterations"))
    return rows


def kernel_rows() -> list[dict]:
    """Voila's kernels while the page is reloaded RELOADS times and then closed."""
    chromium = Path(os.environ.get("KINLIB_CHROMIUM", "/usr/bin/chromium"))
    try:
        import psutil
        from playwright.sync_api import sync_playwright
    except ImportError:
        return [row("lecture", "kernels after reloads (Voila)", None, "kernels",
                    note="playwright or psutil not installed")]
    if not chromium.is_file():
        return [row("lecture", "kernels after reloads (Voila)", None, "kernels",
                    note=f"no Chromium at {chromium}")]
    from autograder.lab.lecture.serve import VOILA_OPTIONS
    from browser.conftest import launch_chromium
    from browser.lab_server import JupyterServer
    from browser.test_lecture_kernels import kernels

    def settle(done, ceiling=120.0):
        deadline = time.monotonic() + ceiling
        while not done(len(kernels(server))) and time.monotonic() < deadline:
            time.sleep(0.25)
        return len(kernels(server))

    rows = []
    with tempfile.TemporaryDirectory(prefix="bench-kernels-") as tmp:
        tmp = Path(tmp)
        (tmp / "demo").mkdir()
        shutil.copy(REPO / "notebooks" / "demo" / "lecture.ipynb", tmp / "demo" / "lecture.ipynb")
        server = JupyterServer.voila_app(tmp / "demo" / "lecture.ipynb", tmp / "voila-state",
                                         options=VOILA_OPTIONS)
        try:
            server.wait_for_log("is filled with")
            with sync_playwright() as playwright:
                context = launch_chromium(playwright, chromium, tmp / "profile", tmp / "chromium-home",
                                          VIEWPORT)
                context.set_default_timeout(300_000)
                page = context.new_page()
                page.goto(server.url(""))
                page.locator(".kin-tabs").wait_for(state="visible")
                counts = []
                for _ in range(RELOADS):
                    page.reload()
                    page.locator(".kin-tabs").wait_for(state="visible")
                    counts.append(settle(lambda n: n <= 2, ceiling=60.0))
                megabytes = [p.memory_info().rss / 2**20 for p in kernels(server)]
                rows.append(row("lecture", f"kernels alive after each of {RELOADS} reloads (Voila)",
                                max(counts), "kernels", target="<= 2", met=max(counts) <= 2,
                                note=f"counts {counts}; RSS {', '.join(f'{mb:.0f}' for mb in megabytes)} MB"))
                page.close()
                closed = time.monotonic()
                left = settle(lambda n: n <= 1)
                gone = time.monotonic() - closed
                rows.append(row("lecture", "page closed -> its kernel gone (Voila)",
                                gone if left <= 1 else None, "s",
                                target="<= 60 s", met=left <= 1 and gone <= 60,
                                note=f"{left} kernel(s) left: the heated one for the next visitor"))
                context.close()
        finally:
            server.stop()
    return rows


def wait_until_kernels_idle(server, quiet: float = 2.0, timeout: float = 300.0) -> bool:
    """Block until the server's kernels have used no CPU for ``quiet`` seconds (the
    preheated kernel has run the page's notebook). False without psutil or on timeout."""
    try:
        import psutil
    except ImportError:
        return False
    deadline, last, since = time.monotonic() + timeout, None, time.monotonic()
    while time.monotonic() < deadline:
        try:
            kernels = [p for p in psutil.Process(server.process.pid).children(recursive=True)
                       if "ipykernel" in " ".join(p.cmdline())]
            used = sum(sum(p.cpu_times()[:2]) for p in kernels)
        except psutil.Error:
            kernels, used = [], None
        if kernels and used == last:
            if time.monotonic() - since >= quiet:
                return True
        else:
            last, since = used, time.monotonic()
        time.sleep(0.25)
    return False


RIG_TRIANGLES = 1000   # a rig's skin has thousands; the markers and the floor far fewer
FIRST_RIG_FRAME = f"""() => (window.kinBrowserDrags || []).some(d => d.views.length
    && d.views[0].renderer && d.views[0].renderer.info
    && d.views[0].renderer.info.render.frame > 0
    && d.views[0].renderer.info.render.triangles >= {RIG_TRIANGLES})"""
"""True once the shown view's three.js renderer has drawn a frame with the rig's skin in it
(``renderer.info`` counts the last frame's triangles), checked on every animation frame:
the time a lecturer sees the rig, without the second or more a screenshot of a WebGL
canvas takes under SwiftShader."""


def browser_rows() -> list[dict]:
    chromium = Path(os.environ.get("KINLIB_CHROMIUM", "/usr/bin/chromium"))
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        return [row("lecture", "page ready (Voila)", None, "s", note="playwright not installed")]
    if not chromium.is_file():
        return [row("lecture", "page ready (Voila)", None, "s", note=f"no Chromium at {chromium}")]
    from browser.conftest import launch_chromium
    from browser.lab_server import JupyterServer
    from browser.pixels import changed, decode_png, not_background

    rows = []
    with tempfile.TemporaryDirectory(prefix="bench-lecture-") as tmp:
        tmp = Path(tmp)
        (tmp / "demo").mkdir()
        shutil.copy(REPO / "notebooks" / "demo" / "lecture.ipynb", tmp / "demo" / "lecture.ipynb")
        try:
            from autograder.lab.lecture.serve import VOILA_OPTIONS
        except ImportError:                              # before autograder.lab.lecture.serve
            VOILA_OPTIONS = None
        heating = time.monotonic()
        server = JupyterServer.voila_app(tmp / "demo" / "lecture.ipynb", tmp / "voila-state",
                                         **({} if VOILA_OPTIONS is None else {"options": VOILA_OPTIONS}))
        if VOILA_OPTIONS is not None:
            server.wait_for_log("is filled with")       # make demo's kernel pool is started ...
            idle = wait_until_kernels_idle(server)      # ... and has run the page's notebook
            rows.append(row("lecture", "server start -> preheated kernel has run the page (make demo)",
                            time.monotonic() - heating if idle else None, "s",
                            note="before anyone opens the page" if idle else "could not tell (psutil)"))
        try:
            with sync_playwright() as playwright:
                context = launch_chromium(playwright, chromium, tmp / "profile", tmp / "chromium-home",
                                          VIEWPORT)
                context.set_default_timeout(300_000)
                page = context.new_page()
                grab = lambda: decode_png(page.locator(".kin-view:visible canvas").first.screenshot())
                started = time.monotonic()
                page.goto(server.url(""), timeout=300_000)
                page.wait_for_function(FIRST_RIG_FRAME, polling="raf", timeout=300_000)
                ready = time.monotonic() - started
                rows.append(row("lecture", "page ready: goto -> first frame of the rig drawn (Voila, 1920x1080)",
                                ready, "s", target=f"<= {PAGE_TARGET_S:g} s", met=ready <= PAGE_TARGET_S,
                                note=f"seen in the page: the view's renderer has drawn a frame of "
                                     f"at least {RIG_TRIANGLES} triangles; {_load()}"))
                page.locator(".kin-view:visible canvas").first.wait_for(state="visible")
                while not_background(grab()).sum() < 3000:
                    time.sleep(0.1)
                seen = time.monotonic() - started
                rows.append(row("lecture", "page ready, seen by a screenshot: goto -> rig in the picture",
                                seen, "s", note=f"{seen - ready:.2f} s after the frame: one screenshot of "
                                                f"the canvas under software WebGL; {_load()}"))
                sliders = page.locator(".kin-pose-slider:visible")
                enabled = [i for i in range(sliders.count())
                           if not sliders.nth(i).locator(".noUi-target[disabled]").count()]
                handle = sliders.nth(enabled[0]).locator(".noUi-handle")
                latencies, look = [], grab
                for k in range(6):
                    before = look()
                    handle.focus()
                    start = time.monotonic()
                    page.keyboard.press("End" if k % 2 == 0 else "Home")
                    while changed(before, after := look()) < 200:
                        if time.monotonic() - start > 60:
                            break
                    latencies.append(time.monotonic() - start)
                    if k == 1:      # the End -> Home step covers both poses: look only there
                        look = _clipped_grab(page, before, after) or grab
                latency = statistics.median(latencies[2:])
                # The loop sees a change only after a screenshot: take one's median time
                # away (measured now, on a still picture), so the row is press -> canvas.
                shots = []
                for _ in range(5):
                    begin = time.monotonic()
                    look()
                    shots.append(time.monotonic() - begin)
                shot = statistics.median(shots)
                net = max(0.0, latency - shot)
                rows.append(row("lecture", "slider-to-canvas: pose slider key press -> canvas changed",
                                1e3 * net, "ms", target=f"<= {SLIDER_TARGET_MS:g} ms",
                                met=1e3 * net <= SLIDER_TARGET_MS,
                                note=f"median of 4, less one screenshot's median time ({1e3 * shot:.0f} "
                                     f"ms; {1e3 * latency:.0f} ms with it; screenshots of the part "
                                     f"of the canvas the step changes{'' if look is not grab else ' (whole canvas)'}"
                                     f"); {_load()}"))
                rows += slider_in_page_rows(page, handle)
                rows += drag_rows(page, grab)
                context.close()
        finally:
            server.stop()
    return rows


def _clipped_grab(page, before, after, pad=16):
    """A grab of only the part of the Pose view's canvas where ``before`` and ``after``
    differ (padded by ``pad`` pixels), or None if they do not differ: a smaller
    screenshot is quicker, so the loop above sees the change sooner after it came."""
    import numpy as np

    from browser.pixels import TOLERANCE, decode_png

    rows, cols = np.nonzero(np.abs(before.astype(int) - after.astype(int)).max(axis=2) > TOLERANCE)
    box = page.locator(".kin-view:visible canvas").first.bounding_box()
    if not len(rows) or box is None:
        return None
    scale = before.shape[1] / box["width"]               # image pixels per CSS pixel
    x0, x1 = max(cols.min() - pad, 0) / scale, min(cols.max() + pad, before.shape[1]) / scale
    y0, y1 = max(rows.min() - pad, 0) / scale, min(rows.max() + pad, before.shape[0]) / scale
    clip = {"x": box["x"] + x0, "y": box["y"] + y0, "width": x1 - x0, "height": y1 - y0}
    return lambda: decode_png(page.screenshot(clip=clip))


IN_PAGE_HOOKS = """(d) => {
  window.kinSlider = [];
  const mark = (what) => window.kinSlider.push([what, performance.now()]);
  const key = () => mark("key"), pose = () => mark("pose"), drawn = () => {
    const renderer = d.views.length && d.views[0].renderer;
    if (renderer && renderer.getContext) renderer.getContext().finish();
    mark("drawn");
  };
  document.addEventListener("keydown", key, true);
  d.model.on("change:pose", pose);
  d.sceneModel.on("afterRender", drawn);
  window.kinSliderOff = () => {
    document.removeEventListener("keydown", key, true);
    d.model.off("change:pose", pose);
    d.sceneModel.off("afterRender", drawn);
  };
}"""
"""Marks, in ``window.kinSlider``, each key press, pose message from the kernel and frame
drawn (after ``gl.finish()``: SwiftShader has rasterised it) of the Pose tab's view;
``window.kinSliderOff()`` takes the hooks away (the drag rows must not wait for gl.finish)."""


def slider_in_page_rows(page, handle) -> list[dict]:
    """The pose slider's step timed inside the page: key press -> pose message -> frame
    drawn (median of 5 steps, End/Home), no screenshot in the loop."""
    from browser.test_lecture_drag import drag_of

    index = drag_of(page)
    page.evaluate(f"(() => ({IN_PAGE_HOOKS})(window.kinBrowserDrags[{index}]))()")
    to_pose, to_drawn = [], []
    for k in range(6):
        handle.focus()
        page.evaluate("window.kinSlider = []")
        page.keyboard.press("End" if k % 2 == 0 else "Home")
        deadline = time.monotonic() + 30                # a hang guard; we wait for the state
        marks = []
        while time.monotonic() < deadline:
            marks = page.evaluate("window.kinSlider")
            pose = next((t for what, t in marks if what == "pose"), None)
            if pose is not None and any(what == "drawn" and t >= pose for what, t in marks):
                break
            time.sleep(0.02)
        key = next((t for what, t in marks if what == "key"), None)
        pose = next((t for what, t in marks if what == "pose"), None)
        drawn = next((t for what, t in marks if what == "drawn" and pose is not None and t >= pose), None)
        if k and None not in (key, pose, drawn):        # the first step warms up
            to_pose.append(pose - key)
            to_drawn.append(drawn - key)
    page.evaluate("window.kinSliderOff()")
    if not to_drawn:
        return [row("lecture", "slider-to-canvas in the page: key press -> frame drawn", None, "ms",
                    note="no pose message or frame seen")]
    drawn_ms, pose_ms = statistics.median(to_drawn), statistics.median(to_pose)
    return [row("lecture", "slider-to-canvas in the page: key press -> frame drawn (gl.finish)",
                drawn_ms, "ms", target=f"<= {SLIDER_TARGET_MS:g} ms", met=drawn_ms <= SLIDER_TARGET_MS,
                note=f"median of {len(to_drawn)}: {pose_ms:.0f} ms to the kernel's pose message, "
                     f"{drawn_ms - pose_ms:.0f} ms from it to the frame rasterised; "
                     f"largest {max(to_drawn):.0f} ms; {_load()}")]


DRAG_S = 4.0
QUICK_DRAGS = 20
REDRAWS_TARGET = 20.0
SETTLE_TARGET_MS = 300.0
DRAG_RIGS = (("hand", "hand"), ("ikea-lamp", "course ikea-lamp"))
"""(menu label prefix, name in the rows): the bundled hand and the course's IKEA lamp."""


def drag_rows(page, grab) -> list[dict]:
    """The drag in the browser (kinlib.views.browser_drag) on each rig of DRAG_RIGS."""
    from browser.console_log import ConsoleLog
    from browser.test_lecture_in_voila import choose_rig, show_tab

    page.console = ConsoleLog(page)
    rows = []
    for prefix, name in DRAG_RIGS:
        labels = page.locator(".kin-rig-select select option").all_inner_texts()
        if not any(label.startswith(prefix) for label in labels):
            rows.append(row("lecture", f"drag in the browser ({name})", None, "redraws/s",
                            note=f"no {prefix!r} in the rig menu"))
            continue
        if not page.locator(".kin-rig-select select").evaluate(
                "(s) => s.options[s.selectedIndex].text").startswith(prefix):
            choose_rig(page, prefix)
        show_tab(page, "IK")
        rows += _drag_rows_of(page, name)
    return rows


def _load() -> str:
    return f"load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"


def _drag_rows_of(page, name) -> list[dict]:
    """Press on target 0 and circle the mouse for ``DRAG_S`` seconds (a move every
    20 ms): canvas redraws per second (the scene's render hook in browser_drag.js),
    mouse moves taken per second, release to the last redraw; then QUICK_DRAGS quick
    press-and-drags (40 px in 3 steps), each of which must end where it was released,
    in the browser and in the kernel's sliders."""
    import numpy as np

    from browser.test_lecture_drag import drag_of, js, press_drag_release, slider_values

    index = drag_of(page)
    x0, y0 = js(page, index, "d.screenOf(0)")
    page.mouse.move(x0, y0)
    page.mouse.down()
    redraws0, moves0 = js(page, index, "d.redraws"), js(page, index, "d.moves")
    started = page.evaluate("performance.now()")
    begin, k = time.monotonic(), 0
    while time.monotonic() - begin < DRAG_S:
        angle = 2 * np.pi * k / 100
        page.mouse.move(x0 - 25 + 25 * np.cos(angle), y0 + 25 * np.sin(angle))
        k += 1
        time.sleep(0.02)
    released = page.evaluate("performance.now()")
    redraws, moves = js(page, index, "d.redraws") - redraws0, js(page, index, "d.moves") - moves0
    load_while_dragging = _load()
    page.mouse.up()
    # Wait for the state "no redraw for 1 s" (a guard of 30 s), then look back.
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        quiet = page.evaluate("performance.now()") - js(page, index, "d.redrawTimes.at(-1)")
        if quiet >= 1000:
            break
        time.sleep(0.1)
    settle_ms = max(0.0, js(page, index, "d.redrawTimes.at(-1)") - released)
    seconds = (released - started) / 1e3
    per_s, moves_per_s = redraws / seconds, moves / seconds
    lost_in_browser = lost_in_kernel = 0
    for q in range(QUICK_DRAGS):
        angle = 2 * np.pi * q / QUICK_DRAGS
        end = press_drag_release(page, index, 0, (40 * np.cos(angle), 40 * np.sin(angle)), steps=3)
        here = js(page, index, "d.targets[0]")
        in_browser = np.allclose(js(page, index, "d.screenOf(0)"), end, atol=1.0)
        deadline, in_kernel = time.monotonic() + 30, False      # a hang guard
        while not in_kernel and time.monotonic() < deadline:
            in_kernel = np.allclose(slider_values(page), here, atol=1.5e-3)
            time.sleep(0.05)
        lost_in_browser += not in_browser
        lost_in_kernel += in_browser and not in_kernel
    lost = lost_in_browser + lost_in_kernel
    quick_load = _load()
    return [
        row("lecture", f"drag in the browser ({name}): canvas redraws per second while the mouse moves",
            per_s, "redraws/s", target=f">= {REDRAWS_TARGET:g} redraws/s", met=per_s >= REDRAWS_TARGET,
            note=f"{moves_per_s:.1f} mouse moves taken per second ({k} sent by Playwright in "
                 f"{DRAG_S:g} s); pixel ratio {js(page, index, 'd.heldPixelRatio')} while held; "
                 f"{load_while_dragging}"),
        row("lecture", f"drag in the browser ({name}): release -> last canvas redraw", settle_ms, "ms",
            target=f"<= {SETTLE_TARGET_MS:g} ms", met=settle_ms <= SETTLE_TARGET_MS,
            note=load_while_dragging),
        row("lecture", f"drag in the browser ({name}): quick press-and-drags lost (of {QUICK_DRAGS})",
            lost, "drags", target="0", met=lost == 0,
            note=f"press, 40 px in 3 steps, release; the target must end there: {lost_in_browser} "
                 f"not in the browser, {lost_in_kernel} not in the kernel's sliders within 30 s; "
                 f"{quick_load}"),
    ]


def measure(quick: bool = False) -> list[dict]:
    rows = race_rows() + race_budget_rows()
    if not quick:
        rows += browser_rows() + kernel_rows()
    return rows


if __name__ == "__main__":
    for one in measure(quick="--quick" in sys.argv):
        print(one)
