"""The lecturer's page (notebooks/demo/lecture.ipynb) in Voila in a real browser.

One page for the module, used as a lecturer would, in this order: the rig
shows; a pose slider moved with the mouse changes the picture; Play animates
the Keyframes tab; choosing another rig in the menu (the desk lamp) renders
it; dragging its IK target and holding it there lowers the distance in the
status line (``kin-ik-status``) as the solver iterates; Race shows its result;
and the console shows no errors beyond console_log.WHITELIST.

At 1920x1080, as on a projector: the picture covers at least 55 % of the
width and the controls' text is at least 18 px (and at 175 % zoom the
controls stay on the screen); pressing on a blue IK target and dragging it
moves its effector there and the picture is still within a second of the
release; a press elsewhere turns the camera; the course hand's skin follows
a pose slider; the race ends with a table on every rig within its budget.

The page's DOM hooks are the CSS classes listed in docs/internals.md, section autograder/lab/lecture/__init__.py.
Voila gives the page no handle on its kernel, so everything here is read
from the page: pixels and the status text. Screenshots: build/screenshots/.
"""
from __future__ import annotations

import os
import re
import time

import numpy as np
import pytest

from .console_log import ConsoleLog
from .pixels import changed, not_background, pixel_groups
from .picture_waits import MIN_CHANGED_PIXELS, MIN_RIG_PIXELS, grab, wait_for_picture

PAGE_TIMEOUT_MS = 180_000
"""Voila runs the page's notebook before showing it: reading the course rigs and
compiling the IK problem take a while on 2 busy cores."""
RACE_TIMEOUT_MS = 180_000


PROJECTOR = {"width": 1920, "height": 1080}
ZOOMED = {"width": 1097, "height": 617}
"""1920x1080 at 175 % zoom: the page gets 1920/1.75 x 1080/1.75 CSS pixels."""


@pytest.fixture(scope="module")
def lecture(browser, voila_server):
    page = browser.new_page()
    page.set_viewport_size(PROJECTOR)
    page.console = ConsoleLog(page)
    started = time.monotonic()
    page.goto(voila_server.url(""), timeout=PAGE_TIMEOUT_MS)
    page.locator(".kin-tabs").wait_for(state="visible", timeout=PAGE_TIMEOUT_MS)
    visible_view(page).wait_for(state="visible", timeout=PAGE_TIMEOUT_MS)
    print(f"lecture page up in {time.monotonic() - started:.1f} s")
    yield page
    page.console.detach()
    page.close()


def visible_view(page):
    """The canvas of the tab shown now."""
    return page.locator(".kin-view:visible canvas").first


def show_tab(page, title: str):
    tab = page.locator(".kin-tabs .lm-TabBar-tab", has_text=title).first
    tab.click()
    page.wait_for_function("(tab) => tab.classList.contains('lm-mod-current')", arg=tab.element_handle())


def rig_is_drawn(image) -> bool:
    return not_background(image).sum() >= MIN_RIG_PIXELS


def ik_distance(page) -> float:
    text = page.locator(".kin-ik-status:visible").first.inner_text()
    match = re.search(r"distance\s+([0-9.eE+-]+)", text)
    assert match, f"no distance in the IK status {text!r}"
    return float(match.group(1))


def test_lecture_page_shows_the_rig(lecture, screenshot):
    image = wait_for_picture(visible_view(lecture), rig_is_drawn, "the Pose tab's view stays blank")
    screenshot(visible_view(lecture), "pose")
    drawn = not_background(image)
    print(f"{drawn.sum()} rig pixels")
    assert not drawn[3:20, 3:20].any() and not drawn[-20:-3, -20:-3].any(), "corners are background"


def test_lecture_layout_fits_a_projector(lecture, screenshot):
    show_tab(lecture, "Pose")
    canvas = visible_view(lecture)
    box = canvas.bounding_box()
    width = lecture.viewport_size["width"]
    print(f"canvas {box['width']:.0f} x {box['height']:.0f} px of a {width} px wide window")
    assert box["width"] >= 0.55 * width, "the picture covers less than 55 % of the width"
    assert box["y"] + box["height"] <= lecture.viewport_size["height"] + 1, "the picture is taller than the window"
    sizes = control_font_sizes(lecture)
    print(f"control text from {min(sizes)} to {max(sizes)} px ({len(sizes)} elements)")
    assert len(sizes) >= 5 and min(sizes) >= 18
    controls = lecture.locator(".kin-controls:visible").first.bounding_box()
    assert controls["x"] >= box["x"] + box["width"] - 1, "the controls are not beside the picture"
    lecture.set_viewport_size(ZOOMED)
    try:
        lecture.wait_for_function(f"() => innerWidth === {ZOOMED['width']}")
        zoomed_canvas = visible_view(lecture).bounding_box()
        zoomed = lecture.locator(".kin-controls:visible").first.bounding_box()
        screenshot(lecture, "zoomed-175")
        print(f"at 175 %: canvas {zoomed_canvas['width']:.0f} px, controls at x = {zoomed['x']:.0f}"
              f" .. {zoomed['x'] + zoomed['width']:.0f}")
        assert zoomed["x"] + zoomed["width"] <= ZOOMED["width"], "controls fall off the screen at 175 %"
        assert zoomed_canvas["x"] + zoomed_canvas["width"] <= ZOOMED["width"]
    finally:
        lecture.set_viewport_size(PROJECTOR)
    # The controls can be hidden: the picture then takes the whole row.
    lecture.locator(".kin-show-controls").click()
    lecture.locator(".kin-controls:visible").first.wait_for(state="hidden")
    lecture.locator(".kin-show-controls").click()
    lecture.locator(".kin-controls:visible").first.wait_for(state="visible")


def control_font_sizes(page) -> list[float]:
    """Font sizes (px) of the visible labels, readouts, menus and buttons of the controls."""
    return page.evaluate("""() => [...document.querySelectorAll(
        '.kin-controls .widget-label, .kin-controls .widget-readout, .kin-controls select,'
        + ' .kin-controls button, .kin-controls .widget-html-content, .kin-rig-select select')]
        .filter(e => e.offsetParent !== null && e.innerText.trim() !== '')
        .map(e => parseFloat(getComputedStyle(e).fontSize))""")


def test_lecture_pose_slider_moved_with_the_mouse_changes_the_picture(lecture, screenshot):
    show_tab(lecture, "Pose")
    canvas = visible_view(lecture)
    before = wait_for_picture(canvas, rig_is_drawn, "the Pose tab's view stays blank")
    sliders = lecture.locator(".kin-pose-slider:visible")
    enabled = [i for i in range(sliders.count())
               if not sliders.nth(i).locator(".noUi-target[disabled]").count()]
    assert enabled, "no enabled pose slider on the Pose tab"
    handle = sliders.nth(1 if 1 in enabled else enabled[0]).locator(".noUi-handle")
    handle.scroll_into_view_if_needed()
    box = handle.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    lecture.mouse.move(x, y)
    lecture.mouse.down()
    lecture.mouse.move(x + 60, y, steps=8)
    lecture.mouse.up()
    after = wait_for_picture(canvas, lambda im: changed(before, im) >= MIN_CHANGED_PIXELS,
                             "the picture did not change after the slider moved")
    screenshot(canvas, "slider-moved")
    print(f"{changed(before, after)} pixels changed")


def test_lecture_play_animates_the_keyframes(lecture, screenshot):
    show_tab(lecture, "Keyframes")
    canvas = visible_view(lecture)
    first = wait_for_picture(canvas, rig_is_drawn, "the Keyframes tab's view stays blank")
    buttons = lecture.locator(".kin-play:visible button")
    buttons.nth(0).click()                                      # play
    try:
        later = wait_for_picture(canvas, lambda im: changed(first, im) >= MIN_CHANGED_PIXELS,
                                 "Play did not change the picture")
        time.sleep(0.5)
        wait_for_picture(canvas, lambda im: changed(later, im) >= MIN_CHANGED_PIXELS,
                         "the animation stopped after one frame")
        screenshot(canvas, "playing")
    finally:
        buttons.nth(1).click()                                  # pause


def blue_target(image):
    """(x, y) pixel centre of the blue target marker farthest to the right, or None."""
    r, g, b = (image[..., c].astype(int) for c in range(3))
    blue = (b > 110) & (b - r > 70) & (b - g > 25)
    ys, xs = np.nonzero(blue)
    if not len(xs):
        return None
    right = np.argmax(xs)
    near = (xs - xs[right]) ** 2 + (ys - ys[right]) ** 2 < 30 ** 2
    return float(xs[near].mean()), float(ys[near].mean())


def orange(image):
    """(h, w) bool: the orange (effector) pixels."""
    r, g, b = (image[..., c].astype(int) for c in range(3))
    return (r > 180) & (r - b > 90) & (g > 100) & (g < 200)


def blobs(mask) -> list[tuple[float, float]]:
    """Centres (x, y) of the 4-connected groups of at least 20 True pixels of ``mask``."""
    return [(x, y) for x, y, _ in pixel_groups(mask)]


def moved_effector(before, after, aim):
    """Centre (x, y) of the orange effector dot nearest ``aim`` among those that moved
    (more than 6 pixels from every dot of ``before``), or None."""
    old = blobs(orange(before))
    moved = [n for n in blobs(orange(after))
             if min((np.hypot(o[0] - n[0], o[1] - n[1]) for o in old), default=np.inf) > 6]
    return min(moved, key=lambda n: np.hypot(n[0] - aim[0], n[1] - aim[1])) if moved else None


def settle_time(locator, since: float, quiet: float = 1.0, timeout: float = 30.0) -> float:
    """Seconds from ``since`` to the last change of the picture, once it has been
    still for ``quiet`` seconds."""
    last = grab(locator)
    changed_at = since
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        now = grab(locator)
        taken = time.monotonic()
        if changed(last, now) > 0:
            changed_at, last = taken, now
        elif taken - changed_at >= quiet:
            return changed_at - since
    pytest.fail(f"the picture kept changing for {timeout:.0f} s")


def test_lecture_pressing_on_an_ik_target_and_dragging_it_moves_the_effector(lecture, screenshot):
    show_tab(lecture, "IK")
    canvas = visible_view(lecture)
    before = wait_for_picture(canvas, lambda im: rig_is_drawn(im) and blue_target(im) is not None,
                              "the IK tab shows no blue target")
    box = canvas.bounding_box()
    target = blue_target(before)
    status = lecture.locator(".kin-ik-status:visible").first
    start_text = status.inner_text()
    press = (box["x"] + target[0], box["y"] + target[1])
    release = (press[0] - 0.03 * box["width"], press[1] + 0.05 * box["height"])   # curling
    lecture.mouse.move(*press)
    lecture.mouse.down()
    # The kernel hears of the press, switches the camera off and shows the drag plane;
    # the status changes with the first solved move.
    for k in range(1, 41):
        lecture.mouse.move(press[0] + k * (release[0] - press[0]) / 40,
                           press[1] + k * (release[1] - press[1]) / 40)
        time.sleep(0.03)
    lecture.mouse.up()
    released = time.monotonic()
    lecture.wait_for_function("([el, text]) => el.innerText !== text",
                              arg=[status.element_handle(), start_text], timeout=30_000)
    settled = settle_time(canvas, released)
    after = grab(canvas)
    screenshot(lecture, "hand-ik-drag")
    aim = (release[0] - box["x"], release[1] - box["y"])
    moved = moved_effector(before, after, aim)
    assert moved is not None, "no effector moved"
    start_gap = float(np.hypot(release[0] - press[0], release[1] - press[1]))
    gap = float(np.hypot(aim[0] - moved[0], aim[1] - moved[1]))
    print(f"status {status.inner_text()!r}; canvas still {settled:.2f} s after the release; "
          f"effector {start_gap:.0f} px -> {gap:.0f} px from the release point")
    assert gap < 0.7 * start_gap, "the effector did not follow the target"
    # 1 s on a machine with a core to spare; the browser draws in software on the same
    # cores, so on a busy machine every frame is slower by about load / cores (the
    # benchmark, bench_lecture_page, reports the time itself). A backlog of moves, as
    # before issue 14, took 5.5-8.5 s at load 2-3: still caught.
    slowdown = max(1.0, os.getloadavg()[0] / (os.cpu_count() or 1))
    assert settled <= 1.0 * slowdown, (f"the picture changed until {settled:.2f} s after the release "
                                       f"(allowed {slowdown:.1f} s at load {os.getloadavg()[0]:.1f})")
    # A press away from the targets turns the camera instead (and moves no target).
    text = status.inner_text()
    still = grab(canvas)
    corner = (box["x"] + 0.1 * box["width"], box["y"] + 0.9 * box["height"])
    lecture.mouse.move(*corner)
    lecture.mouse.down()
    lecture.mouse.move(corner[0] + 150, corner[1] - 40, steps=10)
    lecture.mouse.up()
    wait_for_picture(canvas, lambda im: changed(still, im) >= MIN_CHANGED_PIXELS,
                     "pressing beside the targets did not turn the camera")
    assert status.inner_text() == text, "pressing beside the targets moved a target"


def test_lecture_choosing_another_rig_renders_it(lecture, screenshot):
    show_tab(lecture, "Pose")
    canvas = visible_view(lecture)
    before = wait_for_picture(canvas, rig_is_drawn, "the Pose tab's view stays blank")
    select = lecture.locator(".kin-rig-select select")
    label = next(text for text in select.locator("option").all_inner_texts() if text.startswith("desk-lamp"))
    select.select_option(label=label)
    after = wait_for_picture(visible_view(lecture),
                             lambda im: rig_is_drawn(im) and changed(before, im) >= 5 * MIN_CHANGED_PIXELS,
                             "the picture did not change to the desk lamp")
    screenshot(visible_view(lecture), "desk-lamp")
    print(f"{changed(before, after)} pixels changed")
    move_a_pose_slider(lecture, "End")
    wait_for_picture(visible_view(lecture), lambda im: changed(after, im) >= MIN_CHANGED_PIXELS,
                     "the lamp did not move with its slider")
    screenshot(lecture, "lamp-pose")


def choose_rig(page, prefix: str):
    select = page.locator(".kin-rig-select select")
    label = next(text for text in select.locator("option").all_inner_texts() if text.startswith(prefix))
    select.select_option(label=label)
    page.wait_for_function("(label) => [...document.querySelectorAll('.kin-rig-select select')]"
                           ".some(s => s.options[s.selectedIndex].text === label)", arg=label)
    rig = label.replace("\xa0", " ").split(" (")[0]        # wait for the tabs rebuilt for it
    page.locator(".kin-race-note", has_text=f"{rig}: from the rest pose").wait_for(state="attached")
    return label


def move_a_pose_slider(page, key: str):
    """Press ``key`` (End, Home, ...) on the first enabled pose slider's handle."""
    sliders = page.locator(".kin-pose-slider:visible")
    enabled = [i for i in range(sliders.count())
               if not sliders.nth(i).locator(".noUi-target[disabled]").count()]
    assert enabled, "no enabled pose slider on the Pose tab"
    handle = sliders.nth(enabled[-1]).locator(".noUi-handle")
    handle.focus()
    page.keyboard.press(key)


def pale(image):
    """Skin pixels: the lecture's skin is pale (blended towards white), bones and markers dark."""
    return not_background(image) & (image.min(axis=2) > 150)


def test_lecture_course_hand_skin_moves_with_a_pose_slider(lecture, screenshot):
    show_tab(lecture, "Pose")
    label = choose_rig(lecture, "chimpanzee-hand")
    assert "weights computed" in label.replace("\xa0", " ")
    show_tab(lecture, "Pose")
    canvas = visible_view(lecture)
    time.sleep(0.5)
    before = wait_for_picture(canvas, rig_is_drawn, "the course hand is not drawn")
    bone = lecture.locator(".kin-controls:visible select").first.evaluate(
        "(s) => s.options[s.selectedIndex].text").replace("\xa0", " ")
    assert bone.startswith("bone ") and "(root)" not in bone, f"the course hand opens on {bone!r}"
    move_a_pose_slider(lecture, "End")
    after = wait_for_picture(canvas, lambda im: changed(before, im) >= MIN_CHANGED_PIXELS,
                             "the course hand did not move with its slider")
    skin_moved = int((pale(before) & pale(after) & (np.abs(before.astype(int) - after).max(axis=2) > 24)).sum()
                     + (pale(before) ^ pale(after)).sum())
    screenshot(canvas, "course-hand-posed")
    print(f"bone {bone!r}: {changed(before, after)} pixels changed, {skin_moved} of them skin")
    assert skin_moved >= MIN_CHANGED_PIXELS, "the skin stayed where it was (no weights?)"


def test_lecture_race_ends_with_a_table_on_every_rig(lecture, screenshot):
    select = lecture.locator(".kin-rig-select select")
    labels = [text for text in select.locator("option").all_inner_texts() if "unreadable" not in text]
    assert len(labels) >= 4
    hand = next(label for label in labels if label.startswith("hand"))
    for label in [label for label in labels if label != hand] + [hand]:   # the hand last
        choose_rig(lecture, label)
        rig = label.replace("\xa0", " ").split(" (")[0]        # the tabs are rebuilt for it
        lecture.locator(".kin-race-note", has_text=f"{rig}: from the rest pose").wait_for(state="attached")
        if label == hand:                   # a real race: a target moved far out of reach
            show_tab(lecture, "IK")
            lecture.locator(".kin-controls:visible .widget-slider", has_text="x").last.locator(
                ".noUi-handle").focus()
            lecture.keyboard.press("End")
            lecture.locator(".kin-ik-status:visible").first.wait_for()
            lecture.wait_for_function("() => !document.querySelector('.kin-ik-status:not(.lm-mod-hidden)')"
                                      ".innerText.startsWith('distance 0.00000')")
        show_tab(lecture, "Race")
        budget = float(lecture.locator(".kin-controls:visible .widget-slider", has_text="seconds")
                       .first.locator(".widget-readout").inner_text())
        started = time.monotonic()
        lecture.locator(".kin-race:visible").first.click()
        progress = lecture.locator(".kin-race-progress").first      # empty (no size) until the race
        lecture.wait_for_function("(el) => el.innerText.startsWith('race done')",
                                  arg=progress.element_handle(), timeout=RACE_TIMEOUT_MS)
        wall = time.monotonic() - started
        result = lecture.locator(".kin-race-result:visible").first
        text = result.inner_text()
        kernel_s = float(re.search(r"race done in ([0-9.]+) s", progress.inner_text()).group(1))
        print(f"{label}: race done in {kernel_s:.1f} s (kernel), {wall:.1f} s (page); "
              f"budget {budget:g} s per solver")
        for solver in ("projected gradient descent", "Gauss-Newton", "Levenberg-Marquardt", "IPOPT"):
            assert solver in text, f"{label}: {solver} missing from the table"
        assert result.locator("table tr").count() == 5
        assert result.locator(".kin-race-plot svg").count() == 1
        # Each solver checks the clock between its chunks: one chunk (an IPOPT or
        # Levenberg-Marquardt start) may run past the budget, not more.
        assert kernel_s <= 4 * budget + 4.0, f"{label}: the race took {kernel_s:.1f} s"
    assert "out of reach: best E = " in text, "the hand's far target is not called out of reach"
    screenshot(lecture, "race")


def test_lecture_console_shows_no_errors_beyond_the_whitelist(lecture):
    errors = lecture.console.errors()
    for error in errors:
        print(error)
    assert errors == []
