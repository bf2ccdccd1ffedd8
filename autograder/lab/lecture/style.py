"""The lecture page's look for a projector: large text, the view beside its controls.

The page is one ipywidgets tree; its CSS comes in a ``<style>`` element
inside an HTML widget (``style_widget``), scoped to the class ``kin-app``
so nothing else on a page changes. What it does:

* text of 20 px (ipywidgets' own size variables, so sliders, menus and
  buttons grow with it; descriptions and widths are in em and follow);
* each tab is a row (``beside``): the picture, growing to fill what the
  controls leave (at least 55 % of a 1920 px wide window) but never taller
  than the window, and a controls column of 20 to 32 em; the row wraps, so
  on a narrow window the controls go under the picture instead of off the
  screen (at 175 % zoom of 1920x1080 they still fit beside it);
* the canvas is drawn at ``VIEW_SIZE`` pixels and scaled by CSS to its
  column's width (pythreejs picks with the canvas's displayed size, so the
  mouse still hits what it points at);
* ``kin-hide-controls`` on the app hides every controls column (the
  "controls" toggle of the page), and the picture takes the whole width.
"""
from __future__ import annotations

import ipywidgets as widgets

VIEW_SIZE = (1280, 860)
"""Width and height in pixels of each tab's canvas (before CSS scaling)."""
FONT_PX = 20

CSS = f"""
.kin-app {{
  --jp-widgets-font-size: {FONT_PX}px;
  --jp-widgets-inline-height: {int(FONT_PX * 1.6)}px;
  --jp-widgets-inline-label-width: 6em;
  --jp-ui-font-size1: {FONT_PX}px;
  --jp-content-font-size1: {FONT_PX}px;
  font-size: {FONT_PX}px;
}}
.kin-app .widget-label, .kin-app .widget-readout, .kin-app .widget-html-content,
.kin-app select, .kin-app button, .kin-app .lm-TabBar-tab, .kin-app table,
.kin-app .widget-toggle-button, .kin-app .widget-checkbox label {{
  font-size: {FONT_PX}px !important;
}}
.kin-app .lm-TabBar-tab {{ min-height: 2em; line-height: 2em; padding: 0 1em; }}
.kin-app .widget-html-content {{ line-height: 1.35; }}
.kin-app .kin-row {{ flex-wrap: wrap; align-items: flex-start; gap: 0.5em; }}
.kin-app .kin-picture {{
  flex: 1 1 900px; min-width: 320px;
  max-width: min(100%, calc((100vh - 210px) * {VIEW_SIZE[0] / VIEW_SIZE[1]:.3f}));
}}
.kin-app .kin-picture canvas {{
  width: 100% !important; height: auto !important; max-width: 100%; display: block;
}}
.kin-app .kin-picture .jupyter-widgets, .kin-app .kin-picture .widget-box {{ max-width: 100%; }}
.kin-app .kin-controls {{ flex: 1 1 20em; min-width: 16em; max-width: 32em; }}
.kin-app .kin-controls .widget-hbox {{ flex-wrap: wrap; }}
.kin-app .kin-controls .widget-slider, .kin-app .kin-controls .widget-dropdown,
.kin-app .kin-controls .widget-hslider {{ max-width: 100%; }}
.kin-app.kin-hide-controls .kin-controls {{ display: none !important; }}
.kin-app .kin-race-result table td, .kin-app .kin-race-result table th {{ padding: 0.15em 0.6em; }}
.kin-app .kin-race-plot img, .kin-app .kin-race-plot svg {{ width: 100%; height: auto; }}
"""


def style_widget() -> widgets.HTML:
    """An HTML widget holding the page's ``<style>`` (put it anywhere in the app)."""
    return widgets.HTML(f"<style>{CSS}</style>", layout=widgets.Layout(display="contents"))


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
