"""The workbook's notebooks in JupyterLab in a real browser (Chromium), as a student uses them.

Each source notebook is opened in Lab and run with "Run All Cells"; then,
on the page: no cell shows an error; every 3D view shows the rig (pixels
unlike the background where the kernel says the bones are); moving a pose
slider with the mouse changes the picture; Play animates it; dragging an IK
target with the mouse moves the effector towards it (in the kernel and in
the picture); and the console shows no errors beyond console_log.WHITELIST.

Which notebook has which widget is read from its code (``rig_demo`` and
``euler_demo`` have pose sliders, ``animation_demo`` a Play button,
``ik_demo`` IK targets). Screenshots: build/screenshots/.
"""
from __future__ import annotations

import json
import time

import nbformat
import numpy as np
import pytest

from conftest import REPO

from .kernel_probe import KERNEL_PROBE
from .lab_notebook import LabNotebook
from .picture_waits import (MIN_CHANGED_PIXELS, MIN_RIG_PIXELS, PICTURE_TIMEOUT, wait_for_picture,
                            wait_until)
from .pixels import changed, covered_near, not_background

NOTEBOOKS = sorted((REPO / "notebooks" / "source").glob("*.ipynb"))
WIDGET_CALLS = {"sliders": ("rig_demo(", "euler_demo("), "play": ("animation_demo(",),
                "ik": ("ik_demo(",), "view": ("RigView(", "rig_demo(", "euler_demo(",
                                              "animation_demo(", "ik_demo(")}


def notebooks_with(widget: str) -> list:
    """The source notebooks whose code cells call one of WIDGET_CALLS[widget]."""
    chosen = []
    for path in NOTEBOOKS:
        code = "\n".join(c.source for c in nbformat.read(path, as_version=4).cells
                         if c.cell_type == "code")
        if any(call in code for call in WIDGET_CALLS[widget]):
            chosen.append(pytest.param(path, id=path.stem))
    return chosen


class OpenedNotebook:
    """A notebook run in Lab: ``lab`` (LabNotebook), ``page``, ``views`` (probe), ``console``."""

    def __init__(self, lab, views):
        self.lab, self.page, self.views = lab, lab.page, views
        self.console = lab.page.console

    def output(self, i):
        """The output area holding view ``i``."""
        return self.page.locator(".jp-OutputArea-output").filter(
            has=self.page.locator(".kin-view")).nth(i)

    def canvas(self, i):
        return self.page.locator(".kin-view canvas").nth(i)


@pytest.fixture(scope="module")
def opened(request, browser, lab_server):
    """Open the notebook ``request.param`` in Lab, run all cells; shut its kernel at the end."""
    from .console_log import ConsoleLog

    path = request.param
    page = browser.new_page()
    page.console = ConsoleLog(page)
    lab = LabNotebook(page, lab_server, f"source/{path.name}")
    started = time.monotonic()
    lab.open()
    lab.run_all_cells()
    print(f"{path.stem}: opened and ran in {time.monotonic() - started:.1f} s")
    views = lab.probe()
    notebook = OpenedNotebook(lab, views)
    yield notebook
    page.console.detach()
    try:
        lab.shutdown_kernel()
    finally:
        page.close()


# --- the tests (in this order for each notebook) ---------------------------------------------

@pytest.mark.parametrize("opened", [pytest.param(p, id=p.stem) for p in NOTEBOOKS], indirect=True)
def test_notebook_runs_in_lab_without_error_outputs(opened, screenshot):
    screenshot(opened.page, "page")
    assert opened.lab.error_outputs() == []


@pytest.mark.parametrize("opened", notebooks_with("view"), indirect=True)
def test_every_view_shows_the_rig_where_the_kernel_puts_its_bones(opened, screenshot):
    canvases = opened.page.locator(".kin-view canvas")
    assert canvases.count() == len(opened.views) > 0, "one canvas per displayed view"
    for view in opened.views:
        canvas = opened.canvas(view["index"])
        image = wait_for_picture(canvas, lambda im: not_background(im).sum() >= MIN_RIG_PIXELS,
                                 f"view {view['index']} ({view['rig']}) stays blank")
        image = screenshot(canvas, f"view{view['index']}")
        drawn = not_background(image)
        on_bones = covered_near(drawn, view["bone_middles_px"], radius=4)
        print(f"view {view['index']} ({view['rig']}): {drawn.sum()} rig pixels, "
              f"{on_bones.sum()}/{len(on_bones)} bone middles drawn")
        assert drawn.sum() >= MIN_RIG_PIXELS
        assert on_bones.all(), f"bone middles drawn: {on_bones.tolist()}"
        # and the rig is not all over the picture: the corners (inset by the border) are background
        assert not drawn[3:20, 3:20].any() and not drawn[-20:-3, -20:-3].any()


@pytest.mark.parametrize("opened", notebooks_with("sliders"), indirect=True)
def test_moving_a_pose_slider_with_the_mouse_changes_the_picture(opened, screenshot):
    with_sliders = [v for v in opened.views
                    if opened.output(v["index"]).locator(".kin-pose-slider").count()]
    assert with_sliders, "a notebook calling rig_demo/euler_demo shows pose sliders"
    for view in with_sliders:
        output, canvas = opened.output(view["index"]), opened.canvas(view["index"])
        handle = choose_enabled_slider(opened.lab, output).locator(".noUi-handle")
        before = wait_for_picture(canvas, lambda im: not_background(im).sum() >= MIN_RIG_PIXELS,
                                  "the view stays blank")
        handle.scroll_into_view_if_needed()
        box = handle.bounding_box()
        x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        opened.page.mouse.move(x, y)
        opened.page.mouse.down()
        opened.page.mouse.move(x + 60, y, steps=8)
        opened.page.mouse.up()
        after = wait_for_picture(canvas, lambda im: changed(before, im) >= MIN_CHANGED_PIXELS,
                                 f"view {view['index']}: the picture did not change after the slider moved")
        screenshot(canvas, f"view{view['index']}-slider-moved")
        print(f"view {view['index']}: {changed(before, after)} pixels changed")


def choose_enabled_slider(lab, output):
    """The bend slider (θ2) if it is enabled, else the first enabled pose slider;
    if all shown are disabled (a fixed root), the next bones in the bone list."""
    bone_list = output.locator("select")
    bones = bone_list.first.locator("option").count() if bone_list.count() else 1
    sliders = output.locator(".kin-pose-slider")

    def shown():   # the pose sliders on the page now, once there are some
        return [sliders.nth(i) for i in range(sliders.count()) if sliders.nth(i).is_visible()]

    for bone in range(bones):
        if bone > 0:
            old = [slider.element_handle() for slider in shown()]
            bone_list.first.select_option(index=bone)
            lab.execute("pass")            # the kernel has swapped the sliders shown
            # ... and the page has dropped the old ones (ipywidgets removes a child's view)
            wait_until(lambda: not any(h.evaluate("e => e.isConnected") for h in old),
                       f"the page still shows the sliders of bone {bone - 1} after bone {bone} was chosen")
        wait_until(shown, f"no pose sliders shown for bone {bone}")
        enabled = [i for i in range(sliders.count()) if sliders.nth(i).is_visible()
                   and not sliders.nth(i).locator(".noUi-target[disabled]").count()]
        if enabled:
            return sliders.nth(1 if 1 in enabled else enabled[0])
    pytest.fail("every pose slider of every bone is disabled")


@pytest.mark.parametrize("opened", notebooks_with("play"), indirect=True)
def test_play_animates_the_picture(opened, screenshot):
    with_play = [v for v in opened.views if opened.output(v["index"]).locator(".kin-play").count()]
    assert with_play, "a notebook calling animation_demo shows a Play widget"
    for view in with_play:
        output, canvas = opened.output(view["index"]), opened.canvas(view["index"])
        first = wait_for_picture(canvas, lambda im: not_background(im).sum() >= MIN_RIG_PIXELS,
                                 "the view stays blank")
        buttons = output.locator(".kin-play button")
        buttons.nth(0).click()                                  # play
        try:
            later = wait_for_picture(canvas, lambda im: changed(first, im) >= MIN_CHANGED_PIXELS,
                                     f"view {view['index']}: Play did not change the picture")
            # ... and again from that frame: still moving
            third = wait_for_picture(canvas, lambda im: changed(later, im) >= MIN_CHANGED_PIXELS,
                                     f"view {view['index']}: the animation stopped after one frame")
            screenshot(canvas, f"view{view['index']}-playing")
        finally:
            buttons.nth(1).click()                              # pause
        print(f"view {view['index']}: {changed(first, later)} then {changed(later, third)} pixels changed")


@pytest.mark.parametrize("opened", notebooks_with("ik"), indirect=True)
def test_dragging_an_ik_target_moves_the_effector_towards_it(opened, screenshot):
    ik_views = [v for v in opened.views if v["ik"]]
    assert ik_views, "a notebook calling ik_demo shows IK targets"
    for view in ik_views:
        drag_target_and_check(opened, view, screenshot)


def drag_target_and_check(opened, view, screenshot):
    i = view["index"]
    output, canvas, page = opened.output(i), opened.canvas(i), opened.page
    before_image = wait_for_picture(canvas, lambda im: not_background(im).sum() >= MIN_RIG_PIXELS,
                                    "the view stays blank")
    output.locator(".kin-ik-drag").click()                 # switch dragging on
    opened.lab.execute("pass")                             # the toggle has reached the kernel
    start_state = opened.lab.probe(i)[0]
    target_px = np.array(start_state["targets_px"][0])     # target 0 is the one dragged
    destination_px = reachable_destination(opened.lab, i, target_px)
    canvas.scroll_into_view_if_needed()
    box = canvas.bounding_box()
    origin = np.array([box["x"], box["y"]])
    page.mouse.move(*(origin + target_px))
    page.mouse.down()
    # Twelve moves, each handled by the kernel before the next (a solve of ik_demo's
    # iterations per move): ipywidgets sends a Picker's next point only once the last
    # is done, so moves made faster than the kernel solves are dropped, and how many
    # reached it depended on the machine's load (CI at load 7: the hand's effector 19 %
    # closer, where the test asks for 20 %). Waiting for the kernel's state makes the
    # test about the drag, not the load.
    for step in range(1, DRAG_STEPS + 1):
        page.mouse.move(*(origin + target_px + (destination_px - target_px) * step / DRAG_STEPS))
        lab_quiet(opened.lab)
    page.mouse.up()
    end_state = wait_for_kernel_state(opened.lab, i, start_state)
    after_image = wait_for_picture(canvas, lambda im: changed(before_image, im) >= MIN_CHANGED_PIXELS,
                                   f"view {i}: the picture did not change after the drag")
    screenshot(canvas, f"view{i}-after-drag")
    output.locator(".kin-ik-drag").click()                 # dragging off again

    target = np.array(end_state["targets"][0])
    effector_before = np.array(start_state["effectors"][0])
    effector_after = np.array(end_state["effectors"][0])
    landed_px = np.array(end_state["targets_px"][0])
    print(f"view {i} ({view['rig']}): target dragged {np.linalg.norm(landed_px - target_px):.1f} px "
          f"to {np.linalg.norm(landed_px - destination_px):.1f} px from the mouse; effector to target "
          f"{np.linalg.norm(effector_before - target):.4f} -> {np.linalg.norm(effector_after - target):.4f}; "
          f"{end_state['energy']!r} {end_state['message']!r}")
    # the target follows the mouse (on its camera-facing plane) ...
    assert np.linalg.norm(landed_px - destination_px) < 6
    # ... and the solver brings the effector closer to it (in the kernel)
    assert np.linalg.norm(effector_after - target) < 0.8 * np.linalg.norm(effector_before - target)
    # in pixels: the effector, nearer the mouse on screen, is drawn where the kernel now puts it
    effector_px = np.array(end_state["effectors_px"][0])
    assert np.linalg.norm(effector_px - destination_px) < np.linalg.norm(
        np.array(start_state["effectors_px"][0]) - destination_px)
    differs = np.abs(after_image.astype(int) - before_image.astype(int)).max(axis=2) > 24
    assert covered_near(differs, [effector_px], radius=8).all(), \
        "the picture did not change around the effector"


def reachable_destination(lab, i, target_px, min_distance_px=40):
    """Where to drag target 0 of view ``i``: the screen position of its effector
    in a pose a little away from the current one (so the solver can get there)."""
    for degrees in (20, -20, 40, -40):
        reachable = json.loads(lab.execute(KERNEL_PROBE + f"\n_kin_reachable({i}, {degrees})\n"))
        if np.linalg.norm(np.array(reachable["px"]) - target_px) >= min_distance_px:
            return np.array(reachable["px"])
    pytest.fail(f"view {i}: no pose nearby moves effector 0 by {min_distance_px} px on screen")


DRAG_STEPS = 12


def lab_quiet(lab, timeout=PICTURE_TIMEOUT):
    """Wait until the kernel has handled what the page sent (idle for 0.3 s)."""
    lab.wait_kernel_quiet(seconds=0.3, timeout_ms=int(1000 * timeout))


def wait_for_kernel_state(lab, i, start_state, timeout=PICTURE_TIMEOUT):
    """View ``i``'s state once the kernel has handled the drag: it has been
    idle for a second (the last mouse moves reach it late: ipywidgets sends
    a model's next change only when the previous one is done) and the target
    has moved."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        lab.wait_kernel_quiet(seconds=1.0, timeout_ms=int(1000 * timeout))
        state = lab.probe(i)[0]
        if state["targets"] != start_state["targets"]:
            return state
    pytest.fail(f"view {i}: the target did not move in the kernel after the drag "
                f"(it stayed at {start_state['targets']})")


@pytest.mark.parametrize("opened", [pytest.param(p, id=p.stem) for p in NOTEBOOKS], indirect=True)
def test_console_shows_no_errors_beyond_the_whitelist(opened):
    errors = opened.console.errors()
    for error in errors:
        print(error)
    assert errors == []
