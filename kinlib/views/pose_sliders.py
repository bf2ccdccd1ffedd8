"""PoseSliders: three sliders per bone to pose a rig by hand.

Each bone has a slider for each of its angles (θ1 twist, θ2 bend, θ3 twist,
see kinlib.conventions), limited to the bone's joint limits. A bone list
chooses which bone's sliders are shown, so rigs with many bones stay usable.
It opens on a bone that moves (``opening_bone``), so the first slider a
student touches does something. Every change calls ``on_change(angles)``
with all ``3m`` angles.
"""
from __future__ import annotations

from functools import partial

import ipywidgets as widgets
import numpy as np

from .widget_parts import QuietChanges
from .posing import stacked_angles

ANGLE_NAMES = ("θ1 twist", "θ2 bend", "θ3 twist")
NO_LIMIT = 180.0
"""Range of a slider whose joint has no limit: ``[-180, 180]`` degrees."""


def slider_range(low: float, high: float) -> tuple[float, float]:
    """The range of a slider for a joint limited to ``[low, high]`` degrees.

    An infinite limit becomes ±180 (a whole turn is then within reach); if
    the finite side lies beyond 180, the slider still spans a whole turn.
    """
    lo = float(low) if np.isfinite(low) else -NO_LIMIT
    hi = float(high) if np.isfinite(high) else NO_LIMIT
    if hi < lo:        # e.g. [200, inf): keep the finite side, one turn beyond it
        lo, hi = (lo, lo + 2 * NO_LIMIT) if np.isfinite(low) else (hi - 2 * NO_LIMIT, hi)
    return lo, hi


def movable(bone) -> np.ndarray:
    """(3,) bool: which of the bone's angles may change (``xzx_min < xzx_max``)."""
    return np.asarray(bone.xzx_min, dtype=float) < np.asarray(bone.xzx_max, dtype=float)


def opening_bone(skeleton) -> int:
    """The bone whose sliders a view shows first: one that visibly moves.

    The first bone with a length whose bend (θ2) may change: bending it
    swings its tip and everything it carries. (A twist alone may move
    nothing one can see: the robot arm's turntable spins the upright arm
    about itself.) Else the first bone with any angle that may change; else 0.
    """
    for i, bone in enumerate(skeleton):
        if movable(bone)[1] and bone.length > 0:
            return i
    return next((i for i, bone in enumerate(skeleton) if movable(bone).any()), 0)


def bone_label(rig, i: int) -> str:
    """How the bone list names bone ``i``: its index, parent, and whether it
    is an effector."""
    bone = rig.skeleton[i]
    parent = "root" if bone.parent_index == -1 else f"child of {bone.parent_index}"
    effector = ", effector" if i in set(np.asarray(rig.ik_constraints).tolist()) else ""
    return f"bone {i} ({parent}{effector})"


class PoseSliders(QuietChanges):
    """Sliders for every angle of a rig.

    Parameters
    ----------
    rig : kinlib.Rig
    on_change : callable, ``on_change(angles)``, optional
        Called with the (3m,) angles after every change of a slider, of the
        FK/rest toggle and on Reset. In "rest" mode it still receives the
        sliders' angles: look at ``showing_rest`` to know what to draw.
        Moving a slider while in "rest" switches back to "FK".
    bone : int, optional
        The bone whose sliders are shown first (default ``opening_bone``):
        give the one the text around the view talks about.

    Attributes
    ----------
    widget : ipywidgets.VBox
    sliders : list of 3m ipywidgets.FloatSlider
        ``sliders[3*i + j]`` is angle ``j`` of bone ``i``. A fixed angle
        (``xzx_min == xzx_max``) has a disabled slider.
    bone_selector : ipywidgets.Dropdown
        Which bone's sliders are shown (``bone``: its value).
    mode : ipywidgets.ToggleButtons
        ``"FK"`` or ``"rest"``.
    reset_button : ipywidgets.Button
        Back to the rig's own angles.
    """

    def __init__(self, rig, on_change=None, bone=None):
        self.rig = rig
        self.on_change = on_change
        self._quiet = False
        skeleton = rig.skeleton
        bone = opening_bone(skeleton) if bone is None else bone
        if skeleton and not (isinstance(bone, (int, np.integer)) and 0 <= bone < len(skeleton)):
            raise ValueError(f"PoseSliders: bone must be a bone's index in [0, {len(skeleton)}), "
                             f"got {bone!r}")
        ranges = [slider_range(lo, hi) for bone in skeleton
                  for lo, hi in zip(bone.xzx_min, bone.xzx_max)]
        self._initial = np.array([np.clip(a, lo, hi)
                                  for a, (lo, hi) in zip(stacked_angles(skeleton), ranges)])
        self._angles = self._initial.copy()

        # One Layout and one style for all the sliders: each is a widget model of its own
        # that the browser receives when the page opens (3m sliders, 2 models each saved).
        layout, style = widgets.Layout(width="30em"), widgets.SliderStyle(description_width="5em")
        self.sliders = []
        for index, ((lo, hi), value) in enumerate(zip(ranges, self._initial)):
            slider = widgets.FloatSlider(
                value=value, min=lo, max=hi, step=0.5, description=ANGLE_NAMES[index % 3],
                disabled=lo == hi, continuous_update=True, readout_format=".1f",
                style=style, layout=layout)
            slider.add_class("kin-pose-slider")   # a hook for the browser tests
            slider.observe(partial(self._slider_moved, index), names="value")
            self.sliders.append(slider)
        self._bone_boxes = [widgets.VBox(self.sliders[3 * i:3 * i + 3])
                            for i in range(len(skeleton))]

        self.bone_selector = widgets.Dropdown(
            options=[(bone_label(rig, i), i) for i in range(len(skeleton))],
            value=int(bone) if skeleton else None,
            description="bone", layout=widgets.Layout(width="20em"))
        self.bone_selector.observe(self._bone_chosen, names="value")
        self.mode = widgets.ToggleButtons(options=["FK", "rest"], value="FK",
                                          style={"button_width": "5em"})
        self.mode.observe(self._mode_changed, names="value")
        self.reset_button = widgets.Button(description="Reset", icon="undo",
                                           layout=widgets.Layout(width="7em"))
        self.reset_button.on_click(lambda _button: self.reset())

        self._slider_box = widgets.VBox(self._bone_boxes[int(bone):int(bone) + 1])
        self.widget = widgets.VBox([
            widgets.HBox([self.bone_selector, self.mode, self.reset_button]),
            self._slider_box])

    # --- reacting to the widgets ----------------------------------------------

    def _slider_moved(self, index, change):
        self._angles[index] = change["new"]   # the slider has clamped it to its range
        if self._quiet:
            return
        if self.mode.value == "rest":
            with self._silently():
                self.mode.value = "FK"
        self._notify()

    def _mode_changed(self, change):
        if not self._quiet:
            self._notify()

    def _bone_chosen(self, change):
        if change["new"] is not None:
            self._slider_box.children = (self._bone_boxes[change["new"]],)

    def _notify(self):
        if self.on_change is not None:
            self.on_change(self.angles)

    # --- for the caller -----------------------------------------------------------

    @property
    def angles(self) -> np.ndarray:
        """All angles (3m,) in degrees, as the sliders show them (a copy)."""
        return self._angles.copy()

    @property
    def bone(self) -> int | None:
        """The bone whose sliders are shown."""
        return self.bone_selector.value

    @property
    def showing_rest(self) -> bool:
        """True when the toggle is on "rest"."""
        return self.mode.value == "rest"

    def set_angles(self, A, notify: bool = True):
        """Move the sliders to ``A`` (3m,), clamped to their ranges; then call
        ``on_change`` once (unless ``notify`` is False)."""
        A = np.asarray(A, dtype=float).reshape(-1)
        if A.size != len(self.sliders):
            raise ValueError(f"set_angles: expected {len(self.sliders)} angles, got {A.size}")
        with self._silently():
            for slider, value in zip(self.sliders, A):
                slider.value = float(np.clip(value, slider.min, slider.max))
        if notify:
            self._notify()

    def reset(self):
        """Back to the rig's own angles and to "FK"; calls ``on_change`` once."""
        with self._silently():
            self.mode.value = "FK"
        self.set_angles(self._initial)

    def refresh(self):
        """Call ``on_change`` with the current angles (e.g. to draw the first pose)."""
        self._notify()

    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)
