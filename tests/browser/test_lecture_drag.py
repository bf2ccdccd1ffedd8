"""The IK drag on the lecture page happens in the browser (kinlib.views.browser_drag).

One Voila page for the module (the ``lecture`` fixture of test_lecture_in_voila),
on its IK tab with the bundled hand, used in this order: a press on a target and
a drag move the target with the camera unchanged; ten quick press-and-drags each
end where the mouse was released (in the browser and in the kernel's sliders);
the effector reaches the released target within the solver's tolerance; the
skin in the browser is the kernel's linear blend skinning of the pose it sent.

The browser side is read through ``window.kinBrowserDrags`` (browser_drag.js):
the targets, the camera, the pose received and the skin's vertex array. Rates
(redraws per second, release to last redraw) are rows of bench_lecture_page.
"""
from __future__ import annotations

import re

import numpy as np
import pytest

from .picture_waits import wait_until
from .test_lecture_in_voila import lecture, show_tab, visible_view  # noqa: F401 (the page fixture)

QUICK_DRAGS = 10
DRAG_PX = 40
REACHED_DISTANCE = 1e-4
"""Rig units (metres): the effector's distance to a reachable target once solved."""

# The BrowserDrag of the picture shown now (-1 until its JavaScript knows the view).
FIND = """(canvas) => (window.kinBrowserDrags || []).findIndex(
    d => d.views.some(v => v.renderer && v.renderer.domElement === canvas))"""


def drag_of(page):
    """Index in ``window.kinBrowserDrags`` of the IK tab's drag (waits for its JavaScript)."""
    canvas = visible_view(page)
    box = canvas.bounding_box()
    index = -1

    def found():
        nonlocal index
        page.mouse.move(box["x"] + 5, box["y"] + 5)      # a pointer event: the JS looks up its views
        index = page.evaluate(FIND, canvas.element_handle())
        return index >= 0 and page.evaluate(f"window.kinBrowserDrags[{index}].poses") > 0

    def state():
        drags = page.evaluate("(window.kinBrowserDrags || []).map(d => [d.views.length, d.poses, d.ready])")
        return f"drags (views, poses, ready): {drags}; console: {page.console.errors()[-5:]}"

    try:
        wait_until(found, "the IK tab's browser drag never started (no pose received)")
    except BaseException:
        print(state())
        raise
    return index


def js(page, index, expression):
    return page.evaluate(f"(() => {{ const d = window.kinBrowserDrags[{index}]; return {expression}; }})()")


def slider_values(page):
    """The kernel's x, y, z of the chosen target, as its sliders show them."""
    readouts = page.locator(".kin-controls:visible .widget-slider .widget-readout")
    texts = [readouts.nth(i).inner_text().replace("\u2212", "-") for i in range(readouts.count())]
    return [float(text) for text in texts][-3:]


def ik_distance(page) -> float:
    text = page.locator(".kin-ik-status:visible").first.inner_text()
    match = re.search(r"distance\s+([0-9.eE+-]+)", text)
    assert match, f"no distance in the IK status {text!r}"
    return float(match.group(1))


@pytest.fixture(scope="module")
def ik_page(lecture):  # noqa: F811
    show_tab(lecture, "IK")
    return lecture, drag_of(lecture)


def press_drag_release(page, index, j, offset, steps):
    x, y = js(page, index, f"d.screenOf({j})")
    page.mouse.move(x, y)
    page.mouse.down()
    for k in range(1, steps + 1):
        page.mouse.move(x + offset[0] * k / steps, y + offset[1] * k / steps)
    page.mouse.up()
    return x + offset[0], y + offset[1]


def test_pressing_on_a_target_and_dragging_moves_it_with_the_camera_unchanged(ik_page):
    page, index = ik_page
    camera = js(page, index, "d.cameraState()")
    start = js(page, index, "d.targets[0]")
    end = press_drag_release(page, index, 0, (-30, 25), steps=15)
    assert js(page, index, "d.held") == -1
    moved = js(page, index, "d.targets[0]")
    assert np.linalg.norm(np.subtract(moved, start)) > 0, "the target did not move"
    assert np.allclose(js(page, index, "d.screenOf(0)"), end, atol=1.0), "the target is not under the mouse"
    assert np.allclose(js(page, index, "d.cameraState()"), camera, rtol=0, atol=1e-12), \
        "the camera turned while a target was dragged"
    # A press beside the targets still turns the camera.
    box = visible_view(page).bounding_box()
    corner = (box["x"] + 0.1 * box["width"], box["y"] + 0.9 * box["height"])
    page.mouse.move(*corner)
    page.mouse.down()
    page.mouse.move(corner[0] + 120, corner[1] - 30, steps=6)
    page.mouse.up()
    wait_until(lambda: not np.allclose(js(page, index, "d.cameraState()"), camera),
               "a press beside the targets did not turn the camera")
    assert np.allclose(js(page, index, "d.targets[0]"), moved), "turning the camera moved a target"


def test_quick_press_and_drags_are_never_lost(ik_page):
    page, index = ik_page
    directions = [(DRAG_PX * np.cos(a), DRAG_PX * np.sin(a))
                  for a in np.linspace(0, 2 * np.pi, QUICK_DRAGS, endpoint=False)]
    for k, offset in enumerate(directions):
        before = js(page, index, "d.targets[0]")
        end = press_drag_release(page, index, 0, offset, steps=3)
        after = js(page, index, "d.targets[0]")
        assert not np.allclose(after, before), f"quick drag {k}: the target did not move"
        assert np.allclose(js(page, index, "d.screenOf(0)"), end, atol=1.0), \
            f"quick drag {k}: the target is not where the mouse was released"
        # The kernel has it too: its sliders show the released target (3 decimals).
        wait_until(lambda: np.allclose(slider_values(page), after, atol=1.5e-3),
                   f"quick drag {k}: the kernel's sliders never showed the released target")


def test_the_effector_reaches_the_released_target(ik_page):
    page, index = ik_page
    box = visible_view(page).bounding_box()
    x, y = js(page, index, "d.screenOf(0)")
    towards_centre = (0.06 * (box["x"] + box["width"] / 2 - x), 0.06 * (box["y"] + box["height"] / 2 - y))
    press_drag_release(page, index, 0, towards_centre, steps=5)
    target = np.array(js(page, index, "d.targets[0]"))
    wait_until(lambda: np.linalg.norm(np.array(js(page, index, "d.effectors && d.effectors[0]") or [np.inf] * 3)
                                      - target) <= REACHED_DISTANCE,
               "the effector did not reach the released target")
    wait_until(lambda: ik_distance(page) <= REACHED_DISTANCE, "the status line never reported it")


def test_the_skin_in_the_browser_is_the_kernels_linear_blend_skinning(ik_page):
    import kinlib
    from autograder import reference

    page, index = ik_page
    rig = kinlib.bundled_rig("hand")
    pose = js(page, index, "d.lastPose")
    T = np.asarray(pose["T"], dtype=float).reshape(-1, 4, 4).transpose(0, 2, 1)   # three.js order
    expected = reference.linear_blend_skinning(np.asarray(rig.V, float), rig.skeleton, T,
                                               np.asarray(rig.W, float))
    shown = np.asarray(js(page, index, "d.positions()"), dtype=float).reshape(-1, 3)
    assert shown.shape == expected.shape
    few = (np.asarray(rig.W) != 0).sum(axis=1) <= 4
    assert few.mean() > 0.5, "the test rig has too few vertices with at most 4 weights"
    error = np.abs(shown[few] - expected[few]).max()
    size = np.abs(expected).max()
    print(f"skin: largest difference {error:.2e} (rig size {size:.3f}) on {few.sum()} vertices")
    assert error <= 1e-6 * max(size, 1.0), "the browser's skin differs from the kernel's LBS"
    assert np.abs(shown - np.asarray(rig.V)).max() > 1e-3 * size, "the skin never left the rest pose"
