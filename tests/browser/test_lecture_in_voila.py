"""The lecturer's page (notebooks/demo/lecture.ipynb) in Voila in a real browser.

One page for the module, used as a lecturer would, in this order: the rig
shows; a pose slider moved with the mouse changes the picture; Play animates
the Keyframes tab; choosing another rig in the menu (the desk lamp) renders
it; dragging its IK target and holding it there lowers the distance in the
status line (``kin-ik-status``) as the solver iterates; Race shows its result;
and the console shows no errors beyond console_log.WHITELIST.

The page's DOM hooks are the CSS classes listed in autograder/lecture/__init__.py.
Voila gives the page no handle on its kernel, so everything here is read
from the page: pixels and the status text. Screenshots: build/screenshots/.
"""
from __future__ import annotations

import re
import time

import pytest

from .console_log import ConsoleLog
from .pixels import changed, not_background
from .picture_waits import MIN_CHANGED_PIXELS, MIN_RIG_PIXELS, grab, wait_for_picture

PAGE_TIMEOUT_MS = 180_000
"""Voila runs the page's notebook before showing it: reading the course rigs and
compiling the IK problem take a while on 2 busy cores."""
RACE_TIMEOUT_MS = 180_000


@pytest.fixture(scope="module")
def lecture(browser, voila_server):
    page = browser.new_page()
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


def test_lecture_dragging_an_ik_target_then_holding_it_lowers_the_distance(lecture, screenshot):
    show_tab(lecture, "IK")
    canvas = visible_view(lecture)
    before = wait_for_picture(canvas, rig_is_drawn, "the IK tab's view stays blank")
    # The students' solver, one iteration per move, so the distance shrinks move by move
    # (Levenberg-Marquardt, the default, closes the gap in one).
    solver = lecture.locator(".kin-tabs select:visible").filter(has_text="projected gradient descent").first
    solver.select_option(label="projected gradient descent")
    iterations = lecture.locator(".kin-tabs .widget-slider:visible", has_text="iterations").first
    iterations.locator(".noUi-handle").focus()
    lecture.keyboard.press("Home")
    lecture.wait_for_function("(el) => el.innerText.trim() === '1'",
                              arg=iterations.locator(".widget-readout").element_handle())
    lecture.locator(".kin-ik-drag:visible").first.click()         # switch dragging on
    status = lecture.locator(".kin-ik-status:visible").first
    start_text = status.inner_text()
    box = canvas.bounding_box()
    centre_x, centre_y = box["x"] + 0.5 * box["width"], box["y"] + 0.5 * box["height"]
    # The chosen target follows the mouse anywhere over the picture (on its plane,
    # once the kernel has made the plane pickable): first to the middle ...
    deadline = time.monotonic() + 30
    while status.inner_text() == start_text:
        assert time.monotonic() < deadline, "moving the mouse with drag on changed nothing"
        lecture.mouse.move(centre_x, centre_y + (time.monotonic() * 10 % 2))
        time.sleep(0.2)
    settled = wait_for_stable_distance(lecture)
    # ... then one jump away from there, and hold it.
    x, y = centre_x + 90, centre_y - 70
    jump_text = status.inner_text()
    lecture.mouse.move(x, y)
    lecture.wait_for_function("([el, text]) => el.innerText !== text",
                              arg=[status.element_handle(), jump_text], timeout=30_000)
    first_distance = wait_for_stable_distance(lecture)
    distances = [first_distance]
    for k in range(6):                                          # hold it there, wiggling a pixel
        lecture.mouse.move(x + (k % 2), y)
        distances.append(wait_for_stable_distance(lecture))
    screenshot(canvas, "after-drag")
    lecture.locator(".kin-ik-drag:visible").first.click()         # dragging off
    print(f"status: {start_text!r} -> {status.inner_text()!r}")
    print(f"distance held at the middle {settled:.5f}; after the jump {first_distance:.5f}, "
          f"then {[round(d, 5) for d in distances]}")
    assert changed(before, grab(canvas)) >= MIN_CHANGED_PIXELS
    assert first_distance > 0, "the target did not move away from the effector"
    assert distances[-1] < 0.9 * first_distance


def wait_for_stable_distance(page, timeout=30.0) -> float:
    """The status distance once it has not changed for 0.3 s."""
    deadline = time.monotonic() + timeout
    last, since = None, time.monotonic()
    while time.monotonic() < deadline:
        now = page.locator(".kin-ik-status:visible").first.inner_text()
        if now != last:
            last, since = now, time.monotonic()
        elif time.monotonic() - since >= 0.3:
            return ik_distance(page)
        time.sleep(0.1)
    pytest.fail("the IK status kept changing")


def test_lecture_race_shows_its_result(lecture, screenshot):
    show_tab(lecture, "Race")
    lecture.locator(".kin-race:visible").first.click()
    result = lecture.locator(".kin-race-result").first
    result.wait_for(state="visible", timeout=RACE_TIMEOUT_MS)
    lecture.locator(".kin-race:visible", has_text="Race").first.wait_for(timeout=RACE_TIMEOUT_MS)
    text = result.inner_text()
    screenshot(result, "race")
    print(text[:400])
    for solver in ("Gauss-Newton", "Levenberg-Marquardt", "IPOPT"):
        assert solver in text


def test_lecture_console_shows_no_errors_beyond_the_whitelist(lecture):
    errors = lecture.console.errors()
    for error in errors:
        print(error)
    assert errors == []
