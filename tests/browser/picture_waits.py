"""Waiting on what a view shows: grab its pixels until a condition holds.

No fixed sleeps stand in for "the picture is there": the tests poll the
element's screenshot (or, with ``wait_until``, any state) until it shows what
they wait for. The timeouts are hang guards, not expected durations: a wait
ends as soon as its state holds, and the guard is long enough for software
WebGL on two cores at load 15.
"""
from __future__ import annotations

import time

import numpy as np
import pytest

from .pixels import decode_png

PICTURE_TIMEOUT = 180.0
"""Seconds after which a picture that has not appeared or changed is a failure (a guard)."""
MIN_RIG_PIXELS = 3000
"""A 640x480 view showing a rig has at least this many non-background pixels."""
MIN_CHANGED_PIXELS = 200
"""A picture "changed" when at least this many pixels did."""


def grab(locator) -> np.ndarray:
    """The pixels of ``locator`` now (scrolled into view first)."""
    return decode_png(locator.screenshot())


def wait_until(condition, what: str, timeout=PICTURE_TIMEOUT):
    """Poll ``condition()`` until it is true (and return its value); fail naming ``what``."""
    deadline = time.monotonic() + timeout
    while not (value := condition()):
        if time.monotonic() > deadline:
            pytest.fail(f"after {timeout:.0f} s: {what}")
        time.sleep(0.2)
    return value


def wait_for_picture(locator, condition, what: str, timeout=PICTURE_TIMEOUT) -> np.ndarray:
    """Grab ``locator`` until ``condition(pixels)`` holds; fail naming ``what`` after ``timeout``."""
    deadline = time.monotonic() + timeout
    while True:
        image = grab(locator)
        if condition(image):
            return image
        if time.monotonic() > deadline:
            pytest.fail(f"after {timeout:.0f} s: {what}")
        time.sleep(0.2)
