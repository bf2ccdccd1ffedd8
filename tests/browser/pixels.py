"""Pixels of a screenshot: decoding, background masks, differences, coverage.

All images are (height, width, 3) uint8 RGB numpy arrays.
"""
from __future__ import annotations

import io

import numpy as np
from PIL import Image

BACKGROUND = (0xF6, 0xF6, 0xF6)
"""The views' background colour (kinlib.views.rig_view.BACKGROUND)."""
TOLERANCE = 24
"""A pixel is "not background" when one channel differs by more than this."""


def decode_png(png: bytes) -> np.ndarray:
    """A PNG (e.g. Playwright's screenshot bytes) as an (h, w, 3) uint8 array."""
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def not_background(image: np.ndarray, background=BACKGROUND, tolerance=TOLERANCE) -> np.ndarray:
    """(h, w) bool: pixels that differ from ``background`` by more than ``tolerance``."""
    difference = np.abs(image.astype(int) - np.asarray(background, dtype=int))
    return difference.max(axis=2) > tolerance


def changed(before: np.ndarray, after: np.ndarray, tolerance=TOLERANCE) -> int:
    """Number of pixels that differ by more than ``tolerance`` in some channel."""
    if before.shape != after.shape:
        raise ValueError(f"changed: images have shapes {before.shape} and {after.shape}")
    return int((np.abs(before.astype(int) - after.astype(int)).max(axis=2) > tolerance).sum())


def covered_near(mask: np.ndarray, points_px, radius: int = 4) -> np.ndarray:
    """For each (x, y) point: does ``mask`` hold somewhere in the square of
    half-size ``radius`` around it? (False for points outside the image.)"""
    h, w = mask.shape
    hits = []
    for x, y in np.asarray(points_px, dtype=float).reshape(-1, 2):
        col, row = int(round(x)), int(round(y))
        if not (0 <= col < w and 0 <= row < h):
            hits.append(False)
            continue
        window = mask[max(row - radius, 0):row + radius + 1, max(col - radius, 0):col + radius + 1]
        hits.append(bool(window.any()))
    return np.array(hits)


def pixel_groups(mask, smallest: int = 20) -> list[tuple[float, float, int]]:
    """``(x, y, pixels)`` of each 4-connected group of at least ``smallest`` True pixels
    of the (h, w) boolean ``mask``: its centre and its size."""
    left = set(zip(*np.nonzero(mask)))
    found = []
    while left:
        stack, group = [left.pop()], []
        while stack:
            y, x = stack.pop()
            group.append((y, x))
            for step in ((y + 1, x), (y - 1, x), (y, x + 1), (y, x - 1)):
                if step in left:
                    left.remove(step)
                    stack.append(step)
        if len(group) >= smallest:
            ys, xs = np.array(group).T
            found.append((float(xs.mean()), float(ys.mean()), len(group)))
    return found
