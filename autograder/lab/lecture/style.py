"""The lecture page's look for a projector: large text, a full-screen view, a panel of controls.

The page is one ipywidgets tree; its CSS comes in a ``<style>`` element inside
an HTML widget (``style_widget()``), scoped to the class ``kin-app``: 20 px
text, the page filling the window, each tab a row (``beside(picture,
controls)``) that wraps on a narrow window, and ``kin-hide-controls`` hiding
every panel so the picture takes the window. The canvas is drawn at
``view_size(shown)`` (``VIEW_SIZE`` or ``FULL_VIEW_SIZE``, pixel for pixel on
1920x1080) and scaled by CSS elsewhere. ``fit_menu`` widens a Dropdown to its
longest entry.

Design notes: docs/internals.md, section autograder/lab/lecture/style.py.
"""
from __future__ import annotations

import ipywidgets as widgets

FONT_PX = 20
CONTROLS_EM = 28
"""Width of the controls panel, in em of FONT_PX."""
CHROME_PX = {"shown": 190, "hidden": 112}
"""Height of what is above and below the canvas (header, intro, tab bar, paddings),
with the panel shown and hidden: the canvas gets the rest of the window's height."""
NARROW_PX = 1500
"""Below this window width the header takes two lines (HEADER_PX more chrome)."""
HEADER_PX = 48
"""Height of one header line."""
VIEW_SIZE = (1312, 890)
"""Width and height in pixels of each tab's canvas with the panel shown: about its
size at 1920x1080 (1920 less the panel; 1080 less the header, intro and tab bar)."""
FULL_VIEW_SIZE = (1880, 966)
"""The canvas with the panel hidden: about its size at 1920x1080 (the page less its
margins, the header and the tab bar)."""


def view_size(shown: bool) -> tuple[int, int]:
    """The canvas size with the controls panel ``shown`` or hidden."""
    return VIEW_SIZE if shown else FULL_VIEW_SIZE


def _picture_width(size, chrome) -> str:
    return f"min(100%, calc((100vh - {chrome}px) * {size[0] / size[1]:.4f}))"


CSS = f"""
.kin-app {{
  --jp-widgets-font-size: {FONT_PX}px;
  --jp-widgets-inline-height: {int(FONT_PX * 1.6)}px;
  --jp-widgets-inline-label-width: 6em;
  --jp-ui-font-size1: {FONT_PX}px;
  --jp-content-font-size1: {FONT_PX}px;
  font-size: {FONT_PX}px;
  box-sizing: border-box;
}}
.kin-app .widget-label, .kin-app .widget-readout, .kin-app .widget-html-content,
.kin-app select, .kin-app button, .kin-app .lm-TabBar-tab, .kin-app table,
.kin-app .widget-toggle-button, .kin-app .widget-checkbox label {{
  font-size: {FONT_PX}px !important;
}}
.kin-app .kin-header {{ flex: 0 0 auto; gap: 0.4em 1em; }}
.kin-app .kin-title .widget-html-content {{ font-weight: bold; white-space: nowrap; }}
.kin-app .kin-intro {{ flex: 0 0 auto; }}
.kin-app.kin-hide-controls .kin-intro {{ display: none !important; }}
.kin-app .kin-tabs > .widget-tab-contents {{ padding: 4px; }}
.kin-app .lm-TabBar-tab {{ min-height: 2em; line-height: 2em; padding: 0 1em; }}
.kin-app .widget-html-content {{ line-height: 1.35; }}
.kin-app .jupyter-button, .kin-app .widget-toggle-button {{ min-width: max-content !important; }}
.kin-app .widget-dropdown {{ max-width: 100%; }}
.kin-app .widget-label {{ text-overflow: clip; }}
.kin-app .kin-row {{ flex-wrap: wrap; align-items: flex-start; gap: 0.5em; }}
.kin-app .kin-picture {{
  flex: 1 1 900px; min-width: 320px; max-width: {_picture_width(VIEW_SIZE, CHROME_PX["shown"])};
}}
.kin-app.kin-hide-controls .kin-picture {{
  max-width: {_picture_width(FULL_VIEW_SIZE, CHROME_PX["hidden"])};
}}
@media (max-width: {NARROW_PX}px) {{
  .kin-app .kin-picture {{
    max-width: {_picture_width(VIEW_SIZE, CHROME_PX["shown"] + HEADER_PX)};
  }}
  .kin-app.kin-hide-controls .kin-picture {{
    max-width: {_picture_width(FULL_VIEW_SIZE, CHROME_PX["hidden"] + HEADER_PX)};
  }}
}}
.kin-app .kin-picture canvas {{
  width: 100% !important; height: auto !important; max-width: 100%; display: block;
}}
.kin-app .kin-picture .jupyter-widgets, .kin-app .kin-picture .widget-box {{ max-width: 100%; }}
.kin-app .kin-picture .widget-html:empty, .kin-app .kin-picture .widget-html:has(.widget-html-content:empty) {{
  display: none;
}}
.kin-app .kin-controls {{
  flex: 0 1 {CONTROLS_EM}em; min-width: 16em; max-width: {CONTROLS_EM}em;
  max-height: calc(100vh - {CHROME_PX["shown"] - 60}px); overflow-y: auto; overflow-x: hidden;
}}
.kin-app .kin-controls .widget-hbox {{ flex-wrap: wrap; }}
.kin-app .kin-controls .jupyter-widgets {{
  max-width: calc(100% - 2 * var(--jp-widgets-margin, 2px)); box-sizing: border-box;
}}
.kin-app.kin-hide-controls .kin-controls {{ display: none !important; }}
.kin-app .kin-race-result table td, .kin-app .kin-race-result table th {{ padding: 0.15em 0.6em; }}
.kin-app .kin-race-plot img, .kin-app .kin-race-plot svg {{ width: 100%; height: auto; }}
"""


def style_widget() -> widgets.HTML:
    """An HTML widget holding the page's ``<style>`` (put it anywhere in the app)."""
    return widgets.HTML(f"<style>{CSS}</style>", layout=widgets.Layout(display="contents"))


def fit_menu(dropdown, min_em: float = 8.0) -> None:
    """Make ``dropdown`` wide enough for its longest entry (at least ``min_em`` em), so no
    entry is cut ("chimpanzee-hand (course, weights com…"). A 20 px sans-serif letter
    is at most about 0.62 em wide on average; the arrow and padding take 2.5 em, the
    description its ``description_width`` (assumed 3 em when not set)."""
    labels = [str(option[0] if isinstance(option, tuple) else option) for option in dropdown.options]
    longest = max((len(label) for label in labels), default=0)
    description = dropdown.style.description_width or ("3em" if dropdown.description else "0em")
    description_em = float(description[:-2]) if description.endswith("em") else 3.0
    dropdown.layout.width = f"{max(min_em, 0.62 * longest + 2.5 + description_em):.1f}em"


def beside(picture, controls) -> widgets.HBox:
    """A tab's row: ``picture`` (a view's widget) and a column of ``controls`` beside it.

    Returns the HBox (class ``kin-row``); the picture's box gets
    ``kin-picture``, the column (``.controls``, a VBox) ``kin-controls``.
    """
    picture.add_class("kin-picture")
    column = widgets.VBox(list(controls))
    column.add_class("kin-controls")
    row = widgets.HBox([picture, column])
    row.add_class("kin-row")
    row.controls = column
    return row
