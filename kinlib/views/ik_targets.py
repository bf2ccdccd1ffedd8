"""IKTargets: move inverse-kinematics targets with sliders or the mouse.

Each effector (``rig.ik_constraints``) has a target, shown in the RigView as
a green dot with a line from the effector. Move it with its x, y, z sliders,
or switch on "drag" and move the mouse over the picture: the chosen target
follows the mouse on a plane through it that faces the camera (while "drag"
is on, the camera's orbit controls are off).

``press_to_drag=True`` (the lecture page) drops the toggle: pressing the
mouse on a target drags it, releasing ends it, a press anywhere else orbits
the camera; the drag then happens in the browser (``browser_drag.BrowserDrag``).

Every move calls ``on_move(targets)``; solving the IK is the caller's job
(the notebooks use your ``projected_gradient_descent``).

Design notes: docs/internals.md, section kinlib/views/ik_targets.py.
"""
from __future__ import annotations

from collections import deque
from functools import partial

import ipywidgets as widgets
import numpy as np
import pythreejs as three

from .widget_parts import QuietChanges

ECHOES = 16
"""How many of the values last set on a slider its browser echo may still bring back."""
PLANE_SIZE = 60.0
"""Size of the invisible drag plane, in multiples of the rig's radius."""


class IKTargets(QuietChanges):
    """Targets for a rig's effectors, drawn in (and dragged in) a RigView.

    Parameters
    ----------
    rig : kinlib.Rig
    view : RigView
        The view that shows the targets; its current effector positions are
        the first targets.
    on_move : callable, ``on_move(targets)``, optional
        Called with the (k, 3) targets after every move.
    press_to_drag : bool, default False
        Drag a target by pressing the mouse on it (no "drag" toggle shown);
        see the module docstring.

    Attributes
    ----------
    widget : ipywidgets.VBox
    sliders : list of k lists of 3 ipywidgets.FloatSlider
        ``sliders[j]`` are the x, y, z of target ``j``.
    effector_selector : ipywidgets.Dropdown
        The target that the sliders show and the mouse drags.
    drag_button : ipywidgets.ToggleButton
        While on, the mouse moves the chosen target.
    reset_button : ipywidgets.Button
        Targets back to where they started.
    plane : pythreejs.Mesh
        The invisible plane the mouse is picked on (in the view's rig group,
        so its position is in the rig's coordinates).
    picker : pythreejs.Picker
        Reports the mouse's point on ``plane``, in world coordinates
        (``view.to_rig`` converts).
    handles, press_picker, release_picker : list of pythreejs.Mesh, pythreejs.Picker
        With ``press_to_drag``: the invisible spheres round the targets, and
        the Pickers of "mousedown" on them and "mouseup" on the plane (else
        [] and None).
    dragging : bool
        With ``press_to_drag``: a target is being dragged now (kernel-side drag).
    browser : browser_drag.BrowserDrag or None
        With ``press_to_drag``: the drag in the browser (else None); it is
        the view's ``pose_sink``.
    """

    def __init__(self, rig, view, on_move=None, press_to_drag=False):
        self.rig = rig
        self.view = view
        self.on_move = on_move
        self.press_to_drag = bool(press_to_drag)
        self.dragging = False
        self._quiet = False
        self._bones = np.asarray(rig.ik_constraints, dtype=int).reshape(-1)
        k = len(self._bones)
        self._initial = view.effectors.reshape(k, 3)
        self._targets = self._initial.copy()

        centre, radius = view.centre, view.scale
        self._make_sliders(centre, radius)
        self._make_buttons()
        self._make_pickers(radius)
        self.browser = self._make_browser_drag() if self.press_to_drag and k else None
        self.widget = widgets.VBox(self._show_in_view())

    # --- building the widgets ---------------------------------------------------

    def _make_sliders(self, centre, radius):
        """``sliders`` (x, y, z per target, ±2 radii round the rig's centre) and their boxes."""
        self.sliders = []
        # The last values set_targets gave each slider (see _slider_moved).
        self._given = [[deque(maxlen=ECHOES) for _axis in "xyz"] for _j in range(len(self._bones))]
        for j in range(len(self._bones)):
            row = []
            for axis, name in enumerate("xyz"):
                slider = widgets.FloatSlider(
                    value=self._targets[j, axis], min=centre[axis] - 2 * radius,
                    max=centre[axis] + 2 * radius, step=radius / 500, description=name,
                    continuous_update=True, readout_format=".3f",
                    style={"description_width": "2em"}, layout=widgets.Layout(width="26em"))
                slider.observe(partial(self._slider_moved, j, axis), names="value")
                row.append(slider)
            self.sliders.append(row)
        self._boxes = [widgets.VBox(row) for row in self.sliders]

    def _make_buttons(self):
        """``effector_selector``, ``drag_button`` and ``reset_button``, observed."""
        self.effector_selector = widgets.Dropdown(
            options=[(f"target {j} (tip of bone {b})", j) for j, b in enumerate(self._bones)],
            description="target", layout=widgets.Layout(width="20em"))
        self.effector_selector.observe(self._effector_chosen, names="value")
        self.drag_button = widgets.ToggleButton(
            value=False, description="drag", icon="arrows",
            tooltip="while on, the chosen target follows the mouse over the picture")
        self.drag_button.add_class("kin-ik-drag")   # a hook for the browser tests
        self.drag_button.observe(self._drag_toggled, names="value")
        self.reset_button = widgets.Button(description="Reset targets", icon="undo")
        self.reset_button.on_click(lambda _button: self.set_targets(self._initial))

    def _make_pickers(self, radius):
        """The drag ``plane``, its ``picker``; with ``press_to_drag``, ``handles`` and pickers."""
        # A big plane through the chosen target facing the camera: where the mouse points.
        self.plane = three.Mesh(
            three.PlaneBufferGeometry(width=PLANE_SIZE * radius, height=PLANE_SIZE * radius),
            three.MeshBasicMaterial(transparent=True, opacity=0.0, depthWrite=False,
                                    side="DoubleSide"),
            visible=False)       # three.js does not pick invisible objects: off until dragging
        self.picker = three.Picker(controlling=self.plane, event="mousemove")
        self.picker.observe(self._picked, names="point")
        self.view.camera.observe(self._camera_moved, names="quaternion")
        self.handles, self.press_picker, self.release_picker = [], None, None
        if len(self._bones) and self.press_to_drag:
            size = 1.4 * self.view.target_dots[0].geometry.radius
            self.handles = [three.Mesh(three.SphereBufferGeometry(radius=size, widthSegments=12,
                                                                  heightSegments=8),
                                       three.MeshBasicMaterial(transparent=True, opacity=0.0,
                                                               depthWrite=False),
                                       position=tuple(float(c) for c in point))
                            for point in self._targets]
            self._handle_group = three.Group(children=self.handles)
            self.press_picker = three.Picker(controlling=self._handle_group, event="mousedown")
            self.press_picker.observe(self._pressed, names=["point", "object"])
            self.release_picker = three.Picker(controlling=self.plane, event="mouseup")
            self.release_picker.observe(self._released, names="point")

    def _make_browser_drag(self):
        """The ``BrowserDrag`` of the targets, observed, and the view's ``pose_sink``."""
        from .browser_drag import BrowserDrag     # anywidget: only the lecture page needs it

        browser = BrowserDrag(self.view, self._targets,
                              handle_radius=1.4 * self.view.target_dots[0].geometry.radius)
        browser.observe(self._browser_ready, names="ready")
        browser.observe(self._browser_moved, names="targets")
        browser.observe(self._browser_held, names="held")
        self.view.pose_sink = browser
        return browser

    def _show_in_view(self):
        """Put the plane, pickers and targets into the view; return the controls to show."""
        view = self.view
        if len(self._bones):
            view.add_object(self.plane)
            view.add_control(self.picker)
            if self.press_to_drag:
                view.add_object(self._handle_group)
                view.add_control(self.press_picker)
                view.add_control(self.release_picker)
            view.set_targets(self._targets)
            buttons = [self.effector_selector, self.reset_button] if self.press_to_drag else \
                [self.effector_selector, self.drag_button, self.reset_button]
            controls = [widgets.HBox(buttons), widgets.VBox(self._boxes[:1])]
        else:
            controls = [widgets.HTML("this rig has no IK effectors (rig.ik_constraints is empty)")]
        self._slider_box = controls[-1]
        return controls

    # --- reacting to the browser's drag (BrowserDrag) ---------------------------

    def _browser_ready(self, change):
        if change["new"]:
            self.view.redraw_in_browser()      # the browser needs the effectors for its links

    def _browser_moved(self, change):
        """A target moved by the mouse in the browser (already drawn there): solve for it."""
        if self._quiet:
            return
        self._targets[:] = np.asarray(change["new"], dtype=float).reshape(self._targets.shape)
        self.view.note_targets(self._targets)
        if self.on_move is not None:
            self.on_move(self.targets)

    def _browser_held(self, change):
        if change["new"] >= 0:
            self.effector_selector.value = change["new"]
        else:                                  # released: sliders and markers catch up, quietly
            self.set_targets(self.browser.targets, notify=False)

    def _tell_browser(self):
        if self.browser is not None:
            with self._silently():
                self.browser.targets = [[float(c) for c in point] for point in self._targets]

    # --- reacting to the widgets ------------------------------------------------

    def _slider_moved(self, j, axis, change):
        if self._quiet:
            return
        # The browser's slider rounds a value the kernel gave it to its step and sends that
        # back, perhaps after the kernel has set newer ones: less than half a step from one
        # of the last values set here is such an echo, not a move.
        slider = self.sliders[j][axis]
        given = list(self._given[j][axis]) + [self._targets[j, axis]]
        if min(abs(change["new"] - value) for value in given) <= 0.5 * slider.step * (1 + 1e-9):
            return
        self._targets[j, axis] = change["new"]     # clamped to the slider's range
        self._moved()

    def _effector_chosen(self, change):
        if change["new"] is not None:
            self._slider_box.children = (self._boxes[change["new"]],)
            self._place_plane()

    def _drag_toggled(self, change):
        self.plane.visible = change["new"]
        self.view.orbit.enabled = not change["new"]   # the mouse drags the target, not the camera
        self._place_plane()

    def _camera_moved(self, change):
        if self.drag_button.value or self.dragging:
            self._place_plane()

    # "No hit" leaves a Picker at (0, 0, 0); after a press the kernel puts the
    # release picker somewhere no mouse can reach, so that the next release
    # always changes its point (an unchanged trait sends nothing).
    _UNREACHABLE = (1e30, 1e30, 1e30)

    def _pressed(self, change):
        picked = self.press_picker.object
        if picked is None or picked not in self.handles:
            if self.dragging:          # the release was missed (outside the picture): end now
                self._end_drag()
            return
        with self.release_picker.hold_trait_notifications():
            self.release_picker.point = self._UNREACHABLE
        self.effector_selector.value = self.handles.index(picked)
        self.dragging = True
        self._place_plane()
        self.plane.visible = True
        self.view.orbit.enabled = False        # the mouse drags the target, not the camera

    def _released(self, change):
        if not self.dragging or tuple(change["new"]) == self._UNREACHABLE:
            return
        point = self.view.to_rig(change["new"])
        chosen = self._targets[self.effector_selector.value]
        if self.release_picker.object is self.plane and not np.allclose(point, chosen, rtol=0,
                                                                         atol=1e-12):
            self.set_targets(self._with_chosen_at(point))   # released off the last move's point
        self._end_drag()

    def _end_drag(self):
        self.dragging = False
        self.plane.visible = False
        self.view.orbit.enabled = True
        with self.press_picker.hold_trait_notifications():     # so that the next press is news
            self.press_picker.point, self.press_picker.object = (0.0, 0.0, 0.0), None

    def _place_plane(self):
        """Put the plane through the chosen target, facing the camera."""
        if len(self._bones) == 0:
            return
        j = self.effector_selector.value
        self.plane.position = tuple(float(c) for c in self._targets[j])
        self.plane.quaternion = tuple(self.view.camera.quaternion)  # plane's normal is its z

    def _picked(self, change):
        if not (self.drag_button.value or self.dragging) or len(self._bones) == 0:
            return
        point = tuple(change["new"])
        if self.picker.object is None and point == (0.0, 0.0, 0.0):
            return                    # three.js reports "missed the plane" as (0, 0, 0)
        self.set_targets(self._with_chosen_at(self.view.to_rig(point)))  # world -> rig

    def _with_chosen_at(self, point):
        targets = self._targets.copy()
        targets[self.effector_selector.value] = point
        return targets

    def _moved(self):
        self.view.set_targets(self._targets)
        self._move_handles()
        self._tell_browser()
        if self.on_move is not None:
            self.on_move(self.targets)

    def _move_handles(self):
        for handle, point in zip(self.handles, self._targets):
            handle.position = tuple(float(c) for c in point)

    # --- for the caller -----------------------------------------------------------

    @property
    def targets(self) -> np.ndarray:
        """The (k, 3) targets (a copy)."""
        return self._targets.copy()

    def set_targets(self, points, notify: bool = True):
        """Move the targets to ``points`` (k, 3) (clamped to the sliders'
        ranges), redraw them, and call ``on_move`` once (unless ``notify`` is False)."""
        points = np.asarray(points, dtype=float).reshape(len(self._bones), 3)
        lowest = np.array([[slider.min for slider in row] for row in self.sliders]).reshape(-1, 3)
        highest = np.array([[slider.max for slider in row] for row in self.sliders]).reshape(-1, 3)
        with self._silently():
            for row, given, point in zip(self.sliders, self._given, points):
                for slider, history, value in zip(row, given, point):
                    slider.value = float(np.clip(value, slider.min, slider.max))
                    history.append(slider.value)
        # The sliders' values may be rounded to their step: the targets keep the exact points.
        self._targets[:] = np.clip(points, lowest, highest).reshape(self._targets.shape)
        self.view.set_targets(self._targets)
        self._move_handles()
        self._tell_browser()
        if notify and self.on_move is not None:
            self.on_move(self.targets)

    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)
