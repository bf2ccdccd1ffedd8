"""lecture_app: the whole lecture page in one widget (see the package docstring)."""
from __future__ import annotations

import html

import ipywidgets as widgets
import numpy as np

import autograder.reference
import kinlib
from kinlib.views import animation_demo, rig_demo
from kinlib.workbook import use

from .bone_names import bone_names
from .ik_tab import effectors_for, ik_tab, rest_targets
from .lazy_tabs import LazyTabs
from .race_tab import race_tab
from .rig_menu import rig_menu
from .style import beside, fit_menu, style_widget, view_size

TAB_TITLES = ("Pose", "Keyframes", "IK", "Race")
TITLE = "Skeletal kinematics, live"
INTRO = ("Choose a rig; pose it, play its keyframes, press on a blue ring (an IK target) and "
         "drag it, and its orange dot (the effector) follows; race four IK solvers to the "
         "targets. Everything runs the reference solution. Hide the controls for a full-screen "
         "view.")
MARKER_LEGEND = ("<b style='color:#e69f00'>●</b> orange dot: an effector &nbsp; "
                 "<b style='color:#0072b2'>◎</b> blue ring: its target")
"""Names the IK tab's markers by shape (kinlib.views.markers), above its controls."""
FIRST_RIG = "hand"      # shown first: a tree, weights, keyframes and five effectors
TWIST_PRESET = {"rig": "tentacle", "bone": 11, "twist": 160.0}
"""The tentacle's candy-wrapper preset: one joint twisted far beyond its 30° limit,
where linear blend skinning pinches the tube and dual quaternions keep it round."""


def _view_options(shown=True):
    """RigView options for a tab's picture; ``shown``: is the controls panel shown?"""
    width, height = view_size(shown)
    return {"width": width, "height": height, "projector": True}


def first_movable_bone(rig) -> int:
    """The first bone with an angle that may change (xzx_min < xzx_max), else 0."""
    for i, bone in enumerate(rig.skeleton):
        if np.any(np.asarray(bone.xzx_min) < np.asarray(bone.xzx_max)):
            return i
    return 0


def _name_bones(selector, rig, bundled):
    labels = bone_names(rig, bundled)
    selector.options = [(label, i) for i, label in enumerate(labels)]
    fit_menu(selector)


def _draw_poses_in_browser(view):
    """Let the browser draw ``view``'s poses, as the IK tab's drag does: a slider step
    then sends the bones' transforms (a few hundred numbers), not the skinned mesh
    (``kinlib.views.browser_drag``: a BrowserDrag with no targets to drag)."""
    from kinlib.views.browser_drag import BrowserDrag

    sink = BrowserDrag(view, np.zeros((0, 3)), handle_radius=0.0)
    sink.observe(lambda change: change["new"] and view.redraw_in_browser(), names="ready")
    view.pose_sink = sink


def _pose_tab(rig, bundled=False, shown=True):
    tab = rig_demo(rig, **_view_options(shown))
    _draw_poses_in_browser(tab.view)
    tab.view.widget.add_class("kin-view")
    for slider in tab.sliders.sliders:
        slider.add_class("kin-pose-slider")
        slider.layout.width = "100%"
    selector = tab.sliders.bone_selector
    _name_bones(selector, rig, bundled)
    selector.value = first_movable_bone(rig)
    tab.sliders.mode.style.button_width = "4em"
    tab.skinning.style.button_width = "11em"
    controls = [tab.sliders.widget] + ([tab.skinning] if rig.W is not None else [])
    if not any(not slider.disabled for slider in tab.sliders.sliders):
        controls.insert(0, widgets.HTML("Every joint of this rig is fixed (its limits allow no "
                                        "angle but one): nothing to pose."))
    tab.preset = None
    if bundled and rig.name == TWIST_PRESET["rig"]:
        tab.preset = _twist_preset(tab, rig)
        controls.append(tab.preset)
    row = beside(tab.view.widget, controls)
    row.view, row.sliders, row.skinning, row.preset = tab.view, tab.sliders, tab.skinning, tab.preset
    return row


def _twist_preset(tab, rig):
    """A button posing the tentacle with one joint twisted far (its limit widened for it)."""
    bone, twist = TWIST_PRESET["bone"], TWIST_PRESET["twist"]
    button = widgets.Button(description=f"candy wrapper: twist {twist:g}°", icon="refresh",
                            tooltip="twist one joint far beyond its limit; switch LBS / DQS")
    button.add_class("kin-twist-preset")
    text = widgets.HTML(f"Twists {bone_names(rig, True)[bone]} by {twist:g}° (its joint limit of "
                        f"±{rig.skeleton[bone].xzx_max[0]:g}° widened for the demo). Linear blend "
                        "skinning pinches the tube at that joint (the “candy wrapper”); "
                        "dual quaternion skinning keeps it round.")
    sliders = tab.sliders

    def twist_it(_button=None):
        slider = sliders.sliders[3 * bone]
        slider.min, slider.max = -180.0, 180.0
        sliders.bone_selector.value = bone
        slider.value = twist

    button.on_click(twist_it)
    box = widgets.VBox([button, text])
    box.button, box.apply = button, twist_it
    return box


def _keyframes_tab(rig, shown=True):
    tab = animation_demo(rig, **_view_options(shown))
    tab.view.widget.add_class("kin-view")
    tab.player.play.add_class("kin-play")
    row = beside(tab.view.widget, [tab.player.widget] if rig.fk_anim and any(rig.fk_anim) else [
        widgets.HTML("This rig's file has no keyframes (fk_animation): it stays in its rest "
                     "pose here. Pose it by hand in the Pose tab."), tab.player.widget])
    row.view, row.player = tab.view, tab.player
    return row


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
        The page (class ``kin-app``; see ``style``). From code: ``.rig_select``
        (Dropdown; setting its value rebuilds the tabs), ``.tabs`` (Tab),
        ``.entries`` (list of ``RigEntry``), ``.message`` (HTML: notes,
        unreadable rigs), ``.show_controls``, ``.grid``, ``.axes`` (toggles
        of the header), and the current rig's ``.pose``, ``.keyframes``,
        ``.ik``, ``.race`` tabs (None while an unreadable rig is chosen). A tab
        is built when first shown, or first asked for from code (``lazy_tabs``):
        the page opens with the shown tab's widgets and the Race tab's (small;
        a race builds the IK tab for its targets if it was not).

    Raises
    ------
    ValueError
        If ``course_data`` is given and is not a folder.
    """
    use(autograder.reference)
    entries, note = rig_menu(course_data)
    by_key = {entry.key: entry for entry in entries}
    app = _page(entries, FIRST_RIG if FIRST_RIG in by_key else entries[0].key)
    unreadable = [entry for entry in entries if entry.error]

    def notes(extra=""):
        lines = [note] if note else []
        lines += [f"{entry.path.name}: unreadable — {entry.error}" for entry in unreadable]
        lines += [extra] if extra else []
        return "<br>".join(html.escape(line) for line in lines)

    app.rig_select.observe(lambda change: _show_rig(app, by_key[change["new"]], notes), names="value")
    app.show_controls.observe(lambda change: _show_controls(app, change["new"]), names="value")
    app.grid.observe(lambda _change: _show_helpers(app), names="value")
    app.axes.observe(lambda _change: _show_helpers(app), names="value")
    _show_rig(app, by_key[app.rig_select.value], notes)
    return app


class LecturePage(widgets.VBox):
    """The page's VBox (see ``lecture_app``). Its ``.pose``, ``.keyframes``, ``.ik`` and
    ``.race`` are the current rig's tabs, each built when first shown or asked for
    (``rig_tabs``: a ``LazyTabs``, None while an unreadable rig is chosen)."""

    rig_tabs = None

    def _tab(self, i):
        return None if self.rig_tabs is None else self.rig_tabs.page(i)

    pose = property(lambda self: self._tab(0), doc="The Pose tab (built if it was not).")
    keyframes = property(lambda self: self._tab(1), doc="The Keyframes tab (built if it was not).")
    ik = property(lambda self: self._tab(2), doc="The IK tab (built if it was not).")
    race = property(lambda self: self._tab(3), doc="The Race tab (built if it was not).")


def _page(entries, first_key):
    """The page's widgets, no rig shown yet: the header (rig menu opened at ``first_key``,
    the controls toggle, floor grid and axes), the message line and the empty tabs."""
    select = widgets.Dropdown(options=[(entry.label, entry.key) for entry in entries],
                              value=first_key,
                              description="rig", style={"description_width": "2.5em"},
                              layout=widgets.Layout(width="22em"))
    fit_menu(select)
    select.add_class("kin-rig-select")
    show_controls = widgets.ToggleButton(value=True, description="controls", icon="sliders",
                                         tooltip="show or hide the controls beside the pictures "
                                                 "(hidden: the picture takes the whole screen)")
    show_controls.add_class("kin-show-controls")
    grid = widgets.Checkbox(value=False, description="floor grid", indent=False,
                            layout=widgets.Layout(width="8em"))
    axes = widgets.Checkbox(value=False, description="axes", indent=False,
                            layout=widgets.Layout(width="5em"))
    message = widgets.HTML()
    message.add_class("kin-message")
    title = widgets.HTML(html.escape(TITLE))
    title.add_class("kin-title")
    intro = widgets.HTML(html.escape(INTRO))
    intro.add_class("kin-intro")
    tabs = widgets.Tab()
    tabs.add_class("kin-tabs")
    header = widgets.HBox([title, select, show_controls, grid, axes],
                          layout=widgets.Layout(align_items="center", flex_flow="row wrap"))
    header.add_class("kin-header")
    app = LecturePage([style_widget(), header, intro, message, tabs])
    app.add_class("kin-app")
    app.rig_select, app.tabs, app.entries, app.message = select, tabs, entries, message
    app.show_controls, app.grid, app.axes = show_controls, grid, axes
    app.intro = intro
    return app


def _show_rig(app, entry, notes):
    """Show ``entry``'s rig in the tabs, or say it cannot be read; close the old tabs.
    ``notes(extra)`` is the message line's text. Only the shown tab and the (small) Race
    tab are built now; the others when first shown or asked for (``lazy_tabs``)."""
    tabs, old = app.tabs, app.rig_tabs
    if old is not None:
        old.stop()
    if entry.rig is None:
        app.rig_tabs = None
        tabs.children, tabs.titles = (), ()
        tabs.layout.display = "none"            # no empty frame under the message
        app.message.value = notes(f"{entry.label}: choose another rig")
    else:
        selected = tabs.selected_index if tabs.selected_index is not None else 0
        app.rig_tabs = _rig_tabs(entry, lambda: app.show_controls.value,
                                 on_built=lambda _i, page: _follow_helpers(app, page), tabs=tabs,
                                 now=(selected,))
        tabs.layout.display = None
        tabs.titles = TAB_TITLES
        tabs.selected_index = selected
        app.message.value = notes()
        _build_the_rest_once_drawn(app.rig_tabs, app.rig_tabs.built[selected])
    if old is not None:
        old.close()


def _build_the_rest_once_drawn(lazy, shown_page):
    """Build ``lazy``'s other tabs once the browser has drawn ``shown_page`` (its view's
    pose sink says ``ready``), so they are there when the lecturer turns to them but
    do not hold up the first picture. A page without such a view: at once. Without
    a browser (tests, nbclient) nothing says ready, and tabs are built when shown."""
    sink = getattr(getattr(shown_page, "view", None), "pose_sink", None)
    if sink is None:
        lazy.build_the_rest()
        return

    def drawn(change):
        if change["new"]:
            sink.unobserve(drawn, names="ready")
            lazy.build_the_rest()

    sink.observe(drawn, names="ready")


def _rig_tabs(entry, shown, on_built, tabs, now=(0,)):
    """The Pose, Keyframes, IK and Race tabs of ``entry``'s (readable) rig in ``tabs``
    (a ``LazyTabs``: each built when first needed; the tabs ``now`` and the Race tab
    at once), their pictures sized for the controls panel shown or hidden as
    ``shown()`` says when they are built."""
    rig, bundled = entry.rig, entry.key in kinlib.BUNDLED_RIGS

    def ik_page():
        ik = ik_tab(rig, **_view_options(shown()))
        legend = widgets.HTML(MARKER_LEGEND)
        legend.add_class("kin-marker-legend")
        ik.controls.children = (legend,) + tuple(ik.controls.children)
        ik.targets.effector_selector.options = [
            (label, j) for j, label in enumerate(
                bone_names(ik.rig, bundled)[b] for b in np.asarray(ik.rig.ik_constraints))]
        fit_menu(ik.targets.effector_selector)
        return ik

    def race_page():
        # The race (small, built up front) takes the IK tab's targets; while that tab
        # was never shown nobody moved them from where they start: rest_targets.
        raced = effectors_for(rig)[0]
        return race_tab(raced, lambda: (lazy.built[2].targets.targets if 2 in lazy.built
                                        else rest_targets(raced)))

    lazy = LazyTabs(tabs, [lambda: _pose_tab(rig, bundled, shown()),
                           lambda: _keyframes_tab(rig, shown()), ik_page, race_page],
                    on_built=on_built, now=sorted({*now, 3}))
    return lazy


def _built_views(app):
    """The current rig's tabs built so far that have a picture (Pose, Keyframes, IK)."""
    pages = {} if app.rig_tabs is None else app.rig_tabs.built
    return [page for i, page in sorted(pages.items()) if i < 3]


def _show_helpers(app):
    """The floor grid and axes of every view as the header's checkboxes say."""
    for tab in _built_views(app):
        _follow_helpers(app, tab)


def _follow_helpers(app, tab):
    """The floor grid and axes of ``tab``'s view (if it has one) as the header says."""
    if hasattr(tab, "view"):
        tab.view.grid.visible, tab.view.axes.visible = app.grid.value, app.axes.value


def _show_controls(app, shown: bool):
    """Show or hide the controls beside the pictures (the page's ``kin-hide-controls`` class),
    and draw the pictures at the size they then take (``style.view_size``): pixel for pixel
    on a 1920x1080 screen, rather than a smaller canvas stretched by CSS (blurred)."""
    (app.remove_class if shown else app.add_class)("kin-hide-controls")
    width, height = view_size(shown)
    for tab in _built_views(app):
        renderer = tab.view.renderer
        with renderer.hold_sync():
            renderer.width, renderer.height = width, height
        tab.view.camera.aspect = width / height
