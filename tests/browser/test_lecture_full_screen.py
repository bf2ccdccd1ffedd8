"""The lecture page as a full-screen view (issue 26), in Voila at 1920x1080.

One page for the module (``lecture`` of test_lecture_in_voila), used in this
order: with the controls panel hidden the canvas covers at least 85 % of the
screen and lies inside it, the "controls" toggle still reachable; shown again,
the panel is beside the picture and on the screen; a smaller window scales
the canvas and keeps it inside; no label, button or menu entry is cut; the
intro line is at least 18 px; the IK markers differ in shape (the target's
ring has a hole, where what is behind it shows; the effector's dot is solid)
and keep their colours over the see-through skin; the desk lamp posed at the
ends of its joint limits stays inside the picture.

Everything is read from the page (pixels, boxes, computed styles): Voila
gives the test no handle on the kernel. Screenshots: build/screenshots/.
"""
from __future__ import annotations

import time

import numpy as np
import pytest

from autograder.lab.lecture.style import FULL_VIEW_SIZE, VIEW_SIZE
from kinlib.views.colours import EFFECTOR_COLOUR, TARGET_COLOUR

from .picture_waits import wait_for_picture, wait_until
from .pixels import not_background, pixel_groups
from .test_lecture_in_voila import (PROJECTOR, choose_rig, lecture, rig_is_drawn,  # noqa: F401
                                    settle_time, show_tab, visible_view)

SMALLER = {"width": 1280, "height": 720}


def rgb(colour: str) -> np.ndarray:
    return np.array([int(colour[i:i + 2], 16) for i in (1, 3, 5)])


def near_colour(image, colour: str, tolerance=40) -> np.ndarray:
    """(h, w) bool: pixels within ``tolerance`` of ``colour`` in every channel."""
    return (np.abs(image.astype(int) - rgb(colour)).max(axis=2) <= tolerance)


def bluish(image) -> np.ndarray:
    """Blue-ish pixels, the exact target blue or one tinted by a skin drawn over it."""
    r, g, b = (image[..., c].astype(int) for c in range(3))
    return (b > 110) & (b - r > 60) & (b - g > 20)


def set_panel(page, shown: bool):
    """Click the header's "controls" toggle until the panel is ``shown``; wait for the
    kernel to redraw the canvas at its size for that (``style.view_size``)."""
    hidden = page.evaluate("() => document.querySelector('.kin-app').classList"
                           ".contains('kin-hide-controls')")
    if hidden == shown:
        page.locator(".kin-show-controls").click()
    width = (VIEW_SIZE if shown else FULL_VIEW_SIZE)[0]
    page.wait_for_function(f"() => [...document.querySelectorAll('.kin-view canvas')]"
                           f".filter(c => c.offsetParent !== null).every(c => c.width === {width})")


def inside(box, viewport) -> bool:
    return (box["x"] >= -0.5 and box["y"] >= -0.5 and box["x"] + box["width"] <= viewport["width"] + 0.5
            and box["y"] + box["height"] <= viewport["height"] + 0.5)


def test_with_the_panel_hidden_the_view_covers_85_percent_of_the_screen(lecture, screenshot):
    show_tab(lecture, "Pose")
    set_panel(lecture, shown=False)
    try:
        canvas = visible_view(lecture)
        wait_for_picture(canvas, rig_is_drawn, "the full-screen view stays blank")
        box = canvas.bounding_box()
        screen = lecture.viewport_size
        share = box["width"] * box["height"] / (screen["width"] * screen["height"])
        screenshot(lecture, "panel-hidden")
        app = lecture.locator(".kin-app").bounding_box()
        print(f"app at y = {app['y']:.0f} .. {app['y'] + app['height']:.0f}")
        print(f"panel hidden: canvas {box['width']:.0f} x {box['height']:.0f} at "
              f"({box['x']:.0f}, {box['y']:.0f}): {share:.1%} of {screen['width']}x{screen['height']}")
        assert share >= 0.85, f"the view covers {share:.1%} of the screen"
        assert inside(box, screen), f"the view is cut by the window: {box}"
        assert lecture.locator(".kin-controls:visible").count() == 0
        toggle = lecture.locator(".kin-show-controls").bounding_box()
        assert inside(toggle, screen), "the controls toggle is off the screen"
    finally:
        set_panel(lecture, shown=True)


def test_with_the_panel_shown_the_controls_are_beside_the_view_on_the_screen(lecture, screenshot):
    show_tab(lecture, "Pose")
    set_panel(lecture, shown=True)
    screen = lecture.viewport_size
    box = visible_view(lecture).bounding_box()
    controls = lecture.locator(".kin-controls:visible").first.bounding_box()
    screenshot(lecture, "panel-shown")
    print(f"panel shown: canvas {box['width']:.0f} x {box['height']:.0f}, controls x = "
          f"{controls['x']:.0f} .. {controls['x'] + controls['width']:.0f}")
    assert inside(box, screen) and inside(controls, screen)
    assert controls["x"] >= box["x"] + box["width"] - 1, "the controls are not beside the view"
    assert box["width"] >= 0.6 * screen["width"]
    slider = lecture.locator(".kin-pose-slider:visible .noUi-handle").first
    assert inside(slider.bounding_box(), screen), "a pose slider is off the screen"


def test_a_smaller_window_scales_the_view_and_keeps_it_inside(lecture, screenshot):
    show_tab(lecture, "Pose")
    set_panel(lecture, shown=False)
    lecture.set_viewport_size(SMALLER)
    try:
        lecture.wait_for_function(f"() => innerWidth === {SMALLER['width']}")
        canvas = visible_view(lecture)
        wait_until(lambda: canvas.bounding_box()["width"] < FULL_VIEW_SIZE[0] - 10,
                   "the canvas did not shrink with the window")
        box = canvas.bounding_box()
        screenshot(lecture, "smaller-window")
        print(f"at {SMALLER['width']}x{SMALLER['height']}: canvas {box['width']:.0f} x "
              f"{box['height']:.0f}")
        assert inside(box, SMALLER)
        aspect = FULL_VIEW_SIZE[0] / FULL_VIEW_SIZE[1]
        assert box["width"] / box["height"] == pytest.approx(aspect, rel=0.02), "the picture is stretched"
        # It fills the width, or the height below its top (the header may take two lines).
        below = SMALLER["height"] - box["y"]
        assert box["width"] >= 0.8 * SMALLER["width"] or box["height"] >= 0.8 * below
    finally:
        lecture.set_viewport_size(PROJECTOR)
        lecture.wait_for_function(f"() => innerWidth === {PROJECTOR['width']}")
        set_panel(lecture, shown=True)


CUT_LABELS = """() => {
  const shown = e => e.offsetParent !== null;
  const cut = [];
  for (const e of document.querySelectorAll(
      '.kin-app button, .kin-app .widget-label, .kin-app .lm-TabBar-tab-label,'
      + ' .kin-app .widget-readout, .kin-app .kin-controls, .kin-app .widget-dropdown')) {
    if (shown(e) && e.scrollWidth > e.clientWidth + 1) {
      const right = e.getBoundingClientRect().left + e.clientWidth;
      const over = [...e.querySelectorAll('*')].filter(d => d.getBoundingClientRect().right > right + 1)
        .map(d => d.className).slice(0, 3).join(' | ');
      cut.push(`${e.className}: ${e.innerText.trim().slice(0, 60)} (${e.scrollWidth} > ${e.clientWidth}`
               + (over ? `; past its edge: ${over})` : ')'));
    }
  }
  const context = document.createElement('canvas').getContext('2d');
  for (const select of document.querySelectorAll('.kin-app select')) {
    if (!shown(select)) continue;
    const style = getComputedStyle(select);
    context.font = `${style.fontWeight} ${style.fontSize} ${style.fontFamily}`;
    const room = select.clientWidth - parseFloat(style.paddingLeft) - parseFloat(style.paddingRight) - 20;
    for (const option of select.options) {
      const width = context.measureText(option.text).width;
      if (width > room) cut.push(`option ${option.text} (${width.toFixed(0)} > ${room.toFixed(0)})`);
    }
  }
  return cut;
}"""


def test_no_label_button_or_menu_entry_is_cut(lecture):
    choose_rig(lecture, "hand")
    cut = []
    for title in ("Pose", "Keyframes", "IK", "Race"):
        show_tab(lecture, title)
        cut += [f"{title}: {entry}" for entry in lecture.evaluate(CUT_LABELS)]
    for entry in cut:
        print(entry)
    assert cut == []


def test_the_intro_line_is_at_least_18_px(lecture):
    set_panel(lecture, shown=True)
    size = lecture.locator(".kin-intro .widget-html-content").evaluate(
        "(e) => parseFloat(getComputedStyle(e).fontSize)")
    print(f"intro at {size} px")
    assert size >= 18


def groups(mask) -> list[tuple[float, float, int]]:
    """(x, y, pixels) of the groups of at least 20 True pixels of ``mask``."""
    return pixel_groups(mask)


def band(image, x, y, inner, outer) -> np.ndarray:
    """The pixels (k, 3) at a distance in [inner, outer] from (x, y)."""
    rows, cols = np.indices(image.shape[:2])
    distance = np.hypot(cols - x, rows - y)
    return image[(distance >= inner) & (distance <= outer)]


def test_target_ring_and_effector_dot_differ_in_shape_and_keep_their_colour(lecture, screenshot):
    """At rest every target sits on its effector (a fingertip of the hand, over the skin):
    the dot must show solid in the ring's hole, the ring round it in its own blue."""
    choose_rig(lecture, "hand")
    show_tab(lecture, "IK")
    canvas = visible_view(lecture)
    image = wait_for_picture(canvas, lambda im: len(groups(near_colour(im, EFFECTOR_COLOUR))) >= 5,
                             "the IK tab shows no five effector dots")
    screenshot(canvas, "markers")
    # Radii in the scene (rig_view.PROJECTOR, markers.RING_*): the ring's hole is 1.5
    # and its outer edge 2.16 times the dot's radius.
    from kinlib.views.markers import RING_INNER, RING_OUTER
    from kinlib.views.rig_view import PROJECTOR
    hole, outer = (ratio * PROJECTOR["target"] / PROJECTOR["effector"] for ratio in (RING_INNER, RING_OUTER))
    for x, y, pixels in groups(near_colour(image, EFFECTOR_COLOUR)):
        r = np.sqrt(pixels / np.pi)
        middle = band(image, x, y, 0, 0.6 * r)
        gap = band(image, x, y, 1.1 * r, hole * r - 1)
        ring = band(image, x, y, hole * r + 1, outer * r - 1)
        blue_in_gap, blue_ring = bluish(gap[None]).mean(), bluish(ring[None])[0]
        colour = np.median(ring[blue_ring], axis=0) if blue_ring.any() else np.zeros(3)
        print(f"dot at ({x:.0f}, {y:.0f}), radius {r:.1f} px: ring {blue_ring.mean():.0%} blue, "
              f"median colour {colour}; gap {blue_in_gap:.0%} blue")
        assert near_colour(middle[None], EFFECTOR_COLOUR).all(), "an effector dot is not solid"
        assert blue_in_gap <= 0.2, "the target ring has no hole round its effector"
        assert blue_ring.mean() >= 0.6, "no target ring round an effector at rest"
        # A ring blended with the pale skin drawn over it would be about (103, 157, 201).
        assert np.abs(colour - rgb(TARGET_COLOUR)).max() <= 30, "the skin tints the target ring"


def test_the_desk_lamp_at_its_joint_limits_stays_inside_the_view(lecture, screenshot):
    choose_rig(lecture, "desk-lamp")
    show_tab(lecture, "Pose")
    set_panel(lecture, shown=True)
    canvas = visible_view(lecture)
    wait_for_picture(canvas, rig_is_drawn, "the desk lamp is not drawn")
    bone_menu = lecture.locator(".kin-controls:visible select").first
    bones = bone_menu.locator("option").count()
    for bone in range(bones):
        bone_menu.select_option(index=bone)
        sliders = lecture.locator(".kin-pose-slider:visible")
        for i in range(sliders.count()):
            if sliders.nth(i).locator(".noUi-target[disabled]").count():
                continue
            handle = sliders.nth(i).locator(".noUi-handle")
            handle.focus()
            lecture.keyboard.press("End" if (bone + i) % 2 == 0 else "Home")
    settle_time(canvas, time.monotonic())             # the kernel has drawn the last pose
    image = wait_for_picture(canvas, rig_is_drawn, "the posed lamp is not drawn")
    screenshot(canvas, "lamp-at-limits")
    drawn = not_background(image)
    edges = {"top": drawn[:3].sum(), "bottom": drawn[-3:].sum(),
             "left": drawn[:, :3].sum(), "right": drawn[:, -3:].sum()}
    print(f"lamp at its limits: {drawn.sum()} pixels; on the edges {edges}")
    assert drawn.sum() >= 3000 and not any(edges.values()), "the posed lamp leaves the view"
