"""Colours of the views: one distinct colour per column of the weights.

The mesh is painted by its skinning weights: vertex ``i`` gets
``W[i] @ palette``, a blend of its bones' colours, so you can see at a
glance which bone moves which part of the skin. Each bone's pyramid has the
colour of its own column.
"""
from __future__ import annotations

import colorsys

import numpy as np

OKABE_ITO = {"orange": "#e69f00", "sky blue": "#56b4e9", "bluish green": "#009e73",
             "yellow": "#f0e442", "blue": "#0072b2", "vermillion": "#d55e00",
             "reddish purple": "#cc79a7", "black": "#000000"}
"""Okabe and Ito's eight colours, told apart with every common colour-vision
deficiency (Okabe & Ito 2008, "Color Universal Design"). The IK markers use them."""
EFFECTOR_COLOUR = OKABE_ITO["orange"]
"""The effectors' solid dots."""
TARGET_COLOUR = OKABE_ITO["blue"]
"""The targets' rings (the dot sits in the ring's hole when it has reached it)."""

GREY = np.array([0.62, 0.62, 0.62])
"""The colour of a mesh without weights and of bones with ``weight_index == -1``."""

_GOLDEN_RATIO = (1 + 5 ** 0.5) / 2


def palette(k: int) -> np.ndarray:
    """``k`` distinct, fairly saturated colours.

    Hues step round the colour wheel by the golden ratio, so neighbouring
    columns (usually neighbouring bones) get very different colours, however
    many columns there are.

    Parameters
    ----------
    k : int
        Number of colours (columns of ``W``).

    Returns
    -------
    (k, 3) float ndarray
        RGB in ``[0, 1]``.
    """
    hues = (np.arange(k) / _GOLDEN_RATIO) % 1.0
    lightness = np.where(np.arange(k) % 2 == 0, 0.50, 0.62)  # alternate a little
    return np.array([colorsys.hls_to_rgb(h, l, 0.75) for h, l in zip(hues, lightness)]
                    ).reshape(k, 3)


def weight_colours(W: np.ndarray | None, n: int) -> np.ndarray:
    """Per-vertex colours from skinning weights.

    Parameters
    ----------
    W : (n, k) float array or None
        Skinning weights. ``None`` gives plain grey.
    n : int
        Number of vertices (used when ``W`` is None).

    Returns
    -------
    (n, 3) float32 ndarray
        ``W @ palette(k)``, plus grey for whatever part of a row's weight is
        missing (a row summing to 0.3 is 70 % grey), clipped to ``[0, 1]``.
    """
    if W is None:
        return np.tile(GREY, (n, 1)).astype(np.float32)
    W = np.asarray(W, dtype=float)
    missing = np.clip(1.0 - W.sum(axis=1, keepdims=True), 0.0, 1.0)
    colours = W @ palette(W.shape[1]) + missing * GREY
    return np.clip(colours, 0.0, 1.0).astype(np.float32)


def hex_colour(rgb) -> str:
    """``(r, g, b)`` in ``[0, 1]`` as ``'#rrggbb'``, the form three.js materials take."""
    r, g, b = (int(round(255 * float(np.clip(c, 0, 1)))) for c in rgb)
    return f"#{r:02x}{g:02x}{b:02x}"


def bone_colour(bone, k: int) -> str:
    """The colour of a bone's pyramid: its weight column's, or grey for ``-1``.

    ``k`` is the number of columns of ``W`` (0 if the rig has none).
    """
    if 0 <= bone.weight_index < k:
        return hex_colour(palette(k)[bone.weight_index])
    return hex_colour(GREY)


def message_html(text: str) -> str:
    """A message for a view's label: dark red, monospace, line breaks kept ('' for none)."""
    import html

    if not text:
        return ""
    return ('<div style="color:#9c2b00; font-family:monospace; white-space:pre-wrap">'
            f"{html.escape(text)}</div>")
