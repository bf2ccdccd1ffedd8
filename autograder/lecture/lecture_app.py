"""lecture_app: the whole lecture page in one widget (see the package docstring)."""
from __future__ import annotations

import html

import ipywidgets as widgets
import numpy as np

import autograder.reference
from kinlib.views import animation_demo, rig_demo
from kinlib.workbook import use

from .ik_tab import ik_tab
from .race_tab import race_tab
from .rig_menu import rig_menu

TAB_TITLES = ("Pose", "Keyframes", "IK", "Race")
FIRST_RIG = "hand"      # shown first: a tree, weights, keyframes and five effectors


def _close(widget):
    """Close a widget and the boxes inside it, so the browser drops their views
    (and the pictures their WebGL contexts) when the tabs are rebuilt."""
    for child in getattr(widget, "children", ()):
        if isinstance(child, widgets.Widget):
            _close(child)
    widget.close()


def _pose_tab(rig):
    tab = rig_demo(rig)
    tab.view.widget.add_class("kin-view")
    for slider in tab.sliders.sliders:
        slider.add_class("kin-pose-slider")
    return tab


def _keyframes_tab(rig):
    tab = animation_demo(rig)
    tab.view.widget.add_class("kin-view")
    tab.player.play.add_class("kin-play")
    return tab


def lecture_app(course_data=None):
    """The lecturer's page: choose a rig, then pose it, play it, drag IK targets, race solvers.

    Plugs the reference solution in (``kinlib.workbook.use(autograder.reference)``)
    for the whole kernel: every view runs the reference.

    Parameters
    ----------
    course_data : str or Path or None
        A folder of course rigs (``*.json`` with their meshes and weights) to
        offer besides ours. Without it: ``$KINLIB_COURSE_DATA``, else
        ``../shared/course-data`` beside the repository if it exists.

    Returns
    -------
    ipywidgets.VBox
        The page. From code: ``.rig_select`` (Dropdown; setting its value
        rebuilds the tabs), ``.tabs`` (Tab), ``.entries`` (list of
        ``RigEntry``), ``.message`` (HTML: notes, unreadable rigs), and the
        current rig's ``.pose``, ``.keyframes``, ``.ik``, ``.race`` tabs
        (None while an unreadable rig is chosen).

    Raises
    ------
    ValueError
        If ``course_data`` is given and is not a folder.
    """
    use(autograder.reference)
    entries, note = rig_menu(course_data)
    by_key = {entry.key: entry for entry in entries}
    select = widgets.Dropdown(options=[(entry.label, entry.key) for entry in entries],
                              value=FIRST_RIG if FIRST_RIG in by_key else entries[0].key,
                              description="rig",
                              layout=widgets.Layout(width="28em"))
    select.add_class("kin-rig-select")
    message = widgets.HTML()
    message.add_class("kin-message")
    tabs = widgets.Tab()
    tabs.add_class("kin-tabs")
    app = widgets.VBox([select, message, tabs])
    app.rig_select, app.tabs, app.entries, app.message = select, tabs, entries, message
    unreadable = [entry for entry in entries if entry.error]

    def notes(extra=""):
        lines = [note] if note else []
        lines += [f"{entry.path.name}: unreadable — {entry.error}" for entry in unreadable]
        lines += [extra] if extra else []
        return "<br>".join(html.escape(line) for line in lines)

    def build(key):
        old = tuple(tabs.children)
        entry = by_key[key]
        if entry.rig is None:
            app.pose = app.keyframes = app.ik = app.race = None
            tabs.children, tabs.titles = (), ()
            tabs.layout.display = "none"            # no empty frame under the message
            message.value = notes(f"{entry.label}: choose another rig")
        else:
            rig = entry.rig
            ik = ik_tab(rig)
            app.pose, app.keyframes, app.ik = _pose_tab(rig), _keyframes_tab(rig), ik
            app.race = race_tab(rig, lambda: ik.targets.targets)   # the IK tab's targets, then
            selected = tabs.selected_index
            tabs.children = (app.pose, app.keyframes, app.ik, app.race)
            tabs.layout.display = None
            tabs.titles = TAB_TITLES
            tabs.selected_index = selected if selected is not None else 0
            message.value = notes()
        for tab in old:
            _close(tab)

    select.observe(lambda change: build(change["new"]), names="value")
    build(select.value)
    return app
