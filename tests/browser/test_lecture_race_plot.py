"""The Race tab on the lecture page in Voila at 1920x1080: what it shows while
racing and how big its curves are on screen.

The hand's target is moved out of reach (a real race), Race is pressed, and
every text the progress line shows is recorded in the page (a
MutationObserver, so none is missed between two polls). Then: the running
solver's elapsed seconds were shown for each of the four; the curves' SVG
is shown at least at the width it was drawn for (``race_tab.PLOT_SIZE``),
so its text is at least ``race_tab.PLOT_FONT_PX`` (20) pixels high on screen.
"""
from __future__ import annotations

import importlib
import re
import time

import pytest

from .console_log import ConsoleLog
from .test_lecture_in_voila import PAGE_TIMEOUT_MS, PROJECTOR, RACE_TIMEOUT_MS, show_tab

race_tab = importlib.import_module("autograder.lab.lecture.race_tab")

RECORD_PROGRESS_JS = """
(el) => {
  window.__kinProgress = [];
  new MutationObserver(() => window.__kinProgress.push(el.innerText))
      .observe(el, {subtree: true, childList: true, characterData: true});
}
"""


@pytest.fixture(scope="module")
def raced(browser, voila_server):
    """The lecture page after one race of the hand to a target out of reach."""
    page = browser.new_page()
    page.set_viewport_size(PROJECTOR)
    page.console = ConsoleLog(page)
    page.goto(voila_server.url(""), timeout=PAGE_TIMEOUT_MS)
    page.locator(".kin-tabs").wait_for(state="visible", timeout=PAGE_TIMEOUT_MS)
    show_tab(page, "IK")
    page.locator(".kin-controls:visible .widget-slider", has_text="x").last.locator(".noUi-handle").focus()
    page.keyboard.press("End")
    page.wait_for_function("() => !document.querySelector('.kin-ik-status:not(.lm-mod-hidden)')"
                           ".innerText.startsWith('distance 0.00000')")
    show_tab(page, "Race")
    progress = page.locator(".kin-race-progress").first
    page.evaluate(RECORD_PROGRESS_JS, progress.element_handle())
    started = time.monotonic()
    page.locator(".kin-race:visible").first.click()
    page.wait_for_function("(el) => el.innerText.startsWith('race done')",
                           arg=progress.element_handle(), timeout=RACE_TIMEOUT_MS)
    print(f"race done after {time.monotonic() - started:.1f} s: {progress.inner_text()}")
    yield page
    page.console.detach()
    page.close()


def test_progress_shows_the_running_solvers_elapsed_seconds(raced):
    shown = raced.evaluate("() => window.__kinProgress")
    print(f"{len(shown)} progress texts, e.g. {shown[len(shown) // 2]!r}")
    for number, name in enumerate(race_tab.SOLVER_NAMES, start=1):
        pattern = re.compile(rf"racing: {re.escape(name)} \({number} of 4\): \d+\.\d s of \d+\.\d s")
        assert any(pattern.search(text) for text in shown), f"no elapsed seconds shown for {name}"


def test_race_curves_are_shown_at_the_size_they_are_drawn(raced, screenshot):
    svg = raced.locator(".kin-race-plot svg").first
    svg.scroll_into_view_if_needed()
    box = svg.bounding_box()
    width, height = race_tab.PLOT_SIZE
    shown_font = race_tab.PLOT_FONT_PX * box["width"] / width
    print(f"curves shown {box['width']:.0f} x {box['height']:.0f} px (drawn for {width} x {height}): "
          f"text {shown_font:.1f} px")
    screenshot(svg, "race-curves")
    assert box["width"] >= width - 1 and abs(box["height"] - height) <= 2
    assert shown_font >= 20
