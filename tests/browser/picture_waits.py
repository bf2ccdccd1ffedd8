"""Waiting on what a view shows: grab its pixels until a condition holds.

No fixed sleeps stand in for "the picture is there": the tests poll the
element's screenshot until it shows what they wait for, with a generous
timeout (software WebGL on two busy cores).
"""
from __future__ import annotations

import time

import numpy as np
import pytest

from .pixels import decode_png

PICTURE_TIMEOUT = 30.0
"""Seconds to wait for a picture to appear or change."""
MIN_RIG_PIXELS = 3000
"""A 640x480 view showing a rig has at least this many non-background pixels."""
MIN_CHANGED_PIXELS = 200
"""A picture "changed" when at least this many pixels did."""


def grab(locator) -> np.ndarray:
    """The pixels of ``locator`` now (scrolled into view first)."""
    return decode_png(locator.screenshot())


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
