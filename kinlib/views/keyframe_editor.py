"""KeyframeEditor: make a keyframe animation by hand and watch its curves.

A key is a time and a whole pose of the rig (3 angles per bone): pose the rig
with the sliders, move the time slider, press "add key" ("replace key" on a key);
select a key in the list to move or delete it. The drop-down chooses the
interpolation, a curve plot (one angle of one bone against time) is redrawn on
every change, and Play poses the 3D view. kinlib has no Catmull-Rom of its own
(you write it in notebook 4)::

    from kinlib.views import KeyframeEditor, linear_interpolation
    KeyframeEditor(rig, interpolations={
        "linear": linear_interpolation,
        "Catmull-Rom (yours)": "catmull_rom_interpolation",    # the name: your @student function
        "Kochanek-Bartels": my_kochanek_bartels,              # (keyframes, t, tension, continuity, bias)
    })

An entry is an assignment function's name (called through ``kinlib.workbook.try_call``)
or a function ``f(keyframes, t)``; ``"Kochanek-Bartels"`` (``TCB``) also gets ``tension,
continuity, bias`` from three sliders. One not written or failing shows its message.
"""
from __future__ import annotations

import base64
import io

import ipywidgets as widgets
import numpy as np

from ..workbook import try_call
from .keyframe_player import linear_interpolation
from .pose_sliders import ANGLE_NAMES, PoseSliders, bone_label
from ..checked_array import checked_array
from .posing import stacked_angles
from .widget_parts import MessageLabel, QuietChanges

TCB = "Kochanek-Bartels"
"""The interpolation called with ``(keyframes, t, tension, continuity, bias)``."""
FRAMES_PER_SECOND = 20
CURVE_SAMPLES = 300
MIN_TIMELINE = 2.0     # seconds of timeline at least, so there is room to add keys
TIME_DIGITS = 6        # key times are rounded to this many decimals (so 0.1 + 0.2 == 0.3)


def default_interpolations():
    """``{"linear": kinlib's, "Catmull-Rom (yours)": "catmull_rom_interpolation"}``."""
    return {"linear": linear_interpolation, "Catmull-Rom (yours)": "catmull_rom_interpolation"}


def keys_from_rig(rig):
    """The rig's animation (``rig.fk_anim``, keys per bone) as whole-pose keys.

    One key at each time at which any bone has a key; a bone without a key
    at that time gets kinlib's linear interpolation of its own keys (its
    ``xzx`` if it has none). Returns a list of ``(t, (3m,) angles)``; at
    least one key (the rig's own angles at t = 0 if nothing is animated).
    """
    rest = stacked_angles(rig.skeleton)
    times = sorted({round(float(t), TIME_DIGITS) for keys in rig.fk_anim for t, _ in keys})
    if not times:
        return [(0.0, rest)]
    result = []
    for t in times:
        pose = rest.copy()
        for b, keys in enumerate(rig.fk_anim):
            if keys:
                pose[3 * b:3 * b + 3] = linear_interpolation(keys, t)
        result.append((t, pose))
    return result


class KeyframeEditor(QuietChanges, MessageLabel):
    """Add, move and delete whole-pose keys; choose the interpolation; see the curve.

    Parameters
    ----------
    rig : kinlib.Rig
    keyframes : list of (float, (3m,) array_like), optional
        The starting keys: times (seconds, >= 0, all different) and poses.
        By default the rig's own animation (``keys_from_rig``).
    interpolations : dict of str -> str or callable, optional
        What the drop-down offers (see the module docstring); by default
        ``default_interpolations()``. The first entry is chosen at the start.
    bone : int, optional
        The bone whose angle the curve shows (default: the bone with the most
        keys in ``rig.fk_anim``); ``angle`` (0, 1, 2) which of its angles
        (default: the one that changes most over the keys).
    show_view : bool, default True
        Build a RigView that follows the time (off: no 3D, e.g. in tests).
    fps : int, default 20
        Frames per second of Play.
    **view_options
        Passed to ``RigView``.

    Attributes
    ----------
    widget : ipywidgets.VBox
    keys : list of (float, (3m,) ndarray)
        The keys now, sorted by time (a copy; change them with ``add_key``,
        ``move_key``, ``delete_key``).
    view : RigView or None
    pose_sliders : PoseSliders
        The pose that "add key" stores; moving the time puts the interpolated
        pose on them.
    key_list : ipywidgets.Select
        One line per key; the selected one is what "move" and "delete" act on.
    key_time : ipywidgets.BoundedFloatText
        The time "move key" moves the selected key to.
    add_button, move_button, delete_button : ipywidgets.Button
        ``add_button`` reads "add key", or "replace key" where a key is at the
        time slider's time.
    method : ipywidgets.Dropdown
        The interpolation (a key of ``interpolations``).
    tension, continuity, bias : ipywidgets.FloatSlider
        In [-1, 1]; shown only when ``method`` is ``"Kochanek-Bartels"``.
    curve_bone, curve_angle : ipywidgets.Dropdown
        Which bone and which of its angles the plot shows; choosing a bone
        also shows its pose sliders.
    time_slider : ipywidgets.FloatSlider
    play : ipywidgets.Play
    plot : ipywidgets.Output
        The curve plot, redrawn (as a PNG, ``plot_png``) after every change.
    curve_times, curve_values : (s,) float ndarray
        The plotted curve (NaN from the first time the interpolation failed).
    key_times, key_values : (k,) float ndarray
        The plotted dots: the keys' times and the chosen angle at each.
    label : ipywidgets.HTML
        Messages (``message``): '' when all is well.
    """

    def __init__(self, rig, keyframes=None, interpolations=None, *, bone=None, angle=None,
                 show_view=True, fps=FRAMES_PER_SECOND, **view_options):
        self.rig = rig
        self._m = len(rig.skeleton)
        if self._m == 0:
            raise ValueError("KeyframeEditor: rig has no bones: nothing to animate")
        self._keys = self._checked_keys(keyframes if keyframes is not None else keys_from_rig(rig))
        self.interpolations = dict(default_interpolations() if interpolations is None
                                   else self._checked_interpolations(interpolations))
        self.fps = int(fps)
        if self.fps <= 0:
            raise ValueError(f"KeyframeEditor: fps must be a positive whole number, got {fps!r}")
        self._quiet = False
        self._message = ""
        self._frame_message = ""
        self._curve_message = ""
        self._key_message = ""      # what the last add/move/delete did that one may not expect

        if show_view:
            from .rig_view import RigView
            self.view = RigView(rig, **view_options)
        else:
            self.view = None
        self.pose_sliders = PoseSliders(rig, on_change=self._pose_moved)
        self._build_key_controls()
        self._build_interpolation_controls()
        self._build_curve_controls(bone, angle)
        self._build_time_controls()
        self.label = widgets.HTML()
        self.widget = self._layout()
        self._keys_changed()
        self._show_time()

    # --- building the widgets (in __init__, in this order) ------------------------------

    def _build_key_controls(self):
        """The key list and its "add key", "new time", "move key" and "delete key" controls."""
        self.key_list = widgets.Select(options=[], rows=6, description="keys",
                                       layout=widgets.Layout(width="18em"))
        self.key_time = widgets.BoundedFloatText(value=0.0, min=0.0, max=1e6, step=0.1,
                                                 description="new time", layout=widgets.Layout(width="14em"))
        self.add_button = widgets.Button(description="add key", icon="plus",
                                         tooltip="a key at the current time, from the pose sliders")
        self.move_button = widgets.Button(description="move key", icon="arrows-h",
                                          tooltip="move the selected key to 'new time'")
        self.delete_button = widgets.Button(description="delete key", icon="trash")
        self.add_button.on_click(lambda _b: self.add_key())
        self.move_button.on_click(lambda _b: self._move_selected())
        self.delete_button.on_click(lambda _b: self._delete_selected())
        self.key_list.observe(self._key_selected, names="value")

    def _build_interpolation_controls(self):
        """The interpolation drop-down and the tension, continuity and bias sliders."""
        self.method = widgets.Dropdown(options=list(self.interpolations), description="interpolation",
                                       style={"description_width": "7em"},
                                       layout=widgets.Layout(width="22em"))
        tcb = dict(min=-1.0, max=1.0, step=0.05, value=0.0, continuous_update=False,
                   readout_format=".2f")
        self.tension = widgets.FloatSlider(description="tension", **tcb)
        self.continuity = widgets.FloatSlider(description="continuity", **tcb)
        self.bias = widgets.FloatSlider(description="bias", **tcb)
        self._tcb_box = widgets.VBox([self.tension, self.continuity, self.bias])
        for control in (self.method, self.tension, self.continuity, self.bias):
            control.observe(lambda _change: self._interpolation_changed(), names="value")

    def _build_curve_controls(self, bone, angle):
        """The bone and angle drop-downs of the curve (``bone``, ``angle``: None for the
        liveliest; ValueError if out of range) and the plot."""
        bone = self._liveliest_bone() if bone is None else bone
        if not 0 <= int(bone) < self._m:
            raise ValueError(f"KeyframeEditor: bone must be in [0, {self._m}), got {bone!r}")
        angle = self._liveliest_angle(int(bone)) if angle is None else angle
        if angle not in (0, 1, 2):
            raise ValueError(f"KeyframeEditor: angle must be 0, 1 or 2, got {angle!r}")
        self.curve_bone = widgets.Dropdown(options=[(bone_label(self.rig, i), i) for i in range(self._m)],
                                           value=int(bone), description="curve of",
                                           layout=widgets.Layout(width="22em"))
        self.curve_angle = widgets.Dropdown(options=[(name, j) for j, name in enumerate(ANGLE_NAMES)],
                                            value=angle, layout=widgets.Layout(width="9em"))
        # the pose sliders show the plotted bone, and choosing either changes both
        widgets.link((self.curve_bone, "value"), (self.pose_sliders.bone_selector, "value"))
        self.curve_bone.observe(lambda _change: self.redraw(), names="value")
        self.curve_angle.observe(lambda _change: self.redraw(), names="value")
        self.plot = widgets.Output(layout=widgets.Layout(min_height="260px"))
        self._figure = None

    def _build_time_controls(self):
        """The time slider and Play (``fps`` frames per second)."""
        self.time_slider = widgets.FloatSlider(value=0.0, min=0.0, max=MIN_TIMELINE,
                                               step=1 / self.fps, description="time (s)",
                                               readout_format=".2f", continuous_update=True,
                                               layout=widgets.Layout(width="30em"))
        self.play = widgets.Play(value=0, min=0, max=1, step=1, interval=1000 // self.fps,
                                 repeat=True, description="play")
        self.play.observe(self._frame_ticked, names="value")
        self.time_slider.observe(self._time_moved, names="value")

    def _layout(self) -> widgets.VBox:
        """The whole editor: the 3D view (if any) above the controls and the pose sliders."""
        key_buttons = widgets.VBox([self.add_button, self.key_time, self.move_button,
                                    self.delete_button])
        controls = widgets.VBox([
            widgets.HBox([self.play, self.time_slider]),
            widgets.HBox([self.key_list, key_buttons]),
            self.method, self._tcb_box,
            widgets.HBox([self.curve_bone, self.curve_angle]),
            self.plot, self.label])
        parts = ([self.view.widget] if self.view is not None else []) + [
            widgets.HBox([controls, self.pose_sliders.widget])]
        return widgets.VBox(parts)

    # --- checking what we are given ---------------------------------------------------

    def _checked_keys(self, keyframes):
        angles = 3 * self._m
        keys = []
        try:
            items = list(keyframes)
        except TypeError:
            raise ValueError("KeyframeEditor: keyframes must be a list of (time, pose) pairs") from None
        if not items:
            raise ValueError("KeyframeEditor: keyframes is empty: give at least one (time, pose)")
        for i, item in enumerate(items):
            try:
                t, pose = item
                t = float(t)
                pose = np.asarray(pose, dtype=float).reshape(-1)
            except (TypeError, ValueError):
                raise ValueError(f"KeyframeEditor: keyframes[{i}] must be a pair (time, pose), "
                                 f"got {item!r}") from None
            if pose.size != angles or not np.all(np.isfinite(pose)):
                raise ValueError(f"KeyframeEditor: keyframes[{i}]: the pose must have {angles} finite "
                                 f"angles (3 per bone), got {pose.size}")
            if not np.isfinite(t) or t < 0:
                raise ValueError(f"KeyframeEditor: keyframes[{i}]: time must be >= 0, got {t}")
            keys.append((round(t, TIME_DIGITS), pose.copy()))
        times = [t for t, _ in keys]
        duplicates = sorted({t for t in times if times.count(t) > 1})
        if duplicates:
            raise ValueError(f"KeyframeEditor: keyframes has two keys at the same time "
                             f"(t = {', '.join(f'{t:g}' for t in duplicates)} s): key times must differ")
        return sorted(keys, key=lambda key: key[0])

    @staticmethod
    def _checked_interpolations(interpolations):
        if not isinstance(interpolations, dict) or not interpolations:
            raise ValueError("KeyframeEditor: interpolations must be a non-empty dict "
                             "{name: assignment function name or function}")
        for name, function in interpolations.items():
            if not (isinstance(function, str) or callable(function)):
                raise ValueError(f"KeyframeEditor: interpolations[{name!r}] must be the name of an "
                                 f"assignment function or a function, got {type(function).__name__}")
        return interpolations

    def _liveliest_bone(self):
        """The bone with the most keys in the rig's own animation (else bone 0)."""
        counts = [len(keys) for keys in self.rig.fk_anim]
        return int(np.argmax(counts)) if counts and max(counts) > 0 else 0

    def _liveliest_angle(self, bone):
        """The angle of ``bone`` that changes most over the editor's keys."""
        poses = np.array([pose[3 * bone:3 * bone + 3] for _, pose in self._keys])
        return int(np.argmax(np.ptp(poses, axis=0)))

    # --- the keys -----------------------------------------------------------------------

    @property
    def keys(self):
        """The keys ``(t, (3m,) angles)``, sorted by time (copies)."""
        return [(t, pose.copy()) for t, pose in self._keys]

    def add_key(self, t=None, pose=None):
        """Add a key at time ``t`` (default: the time slider's) with ``pose``
        (default: the pose sliders' angles). A key already at that time gets
        the new pose, and ``message`` says so (its old pose is gone). Returns
        the new key's index."""
        t = self.time if t is None else float(t)
        pose = self.pose_sliders.angles if pose is None else np.asarray(pose, dtype=float).reshape(-1)
        if pose.size != 3 * self._m:
            raise ValueError(f"add_key: pose must have {3 * self._m} angles, got {pose.size}")
        if not np.isfinite(t) or t < 0:
            self.message = f"add key: the time must be >= 0, got {t}"
            return None
        t = round(t, TIME_DIGITS)
        replaced = self._key_at(t) is not None
        keys = [key for key in self._keys if key[0] != t] + [(t, pose.copy())]
        self._keys = sorted(keys, key=lambda key: key[0])
        self._key_message = (f"add key: replaced the key at t = {t:g} s with this pose (its old "
                             "pose is gone; move the time slider off a key to add a new one)"
                             if replaced else "")
        self._keys_changed(select=t)
        return self._index_of(t)

    def move_key(self, index, t):
        """Move key ``index`` to time ``t``. Refused, with a message, if
        another key is at ``t`` (two keys at one time have no curve between
        them) or ``t < 0``. Returns True if the key moved."""
        index = self._checked_index(index, "move_key")
        t = float(t)
        if not np.isfinite(t) or t < 0:
            self.message = f"move key: the time must be >= 0, got {t}"
            return False
        t = round(t, TIME_DIGITS)
        self._key_message = ""
        others = [key for i, key in enumerate(self._keys) if i != index]
        if any(key[0] == t for key in others):
            self.message = (f"move key: there is already a key at t = {t:g} s; key times must "
                            "differ (delete that key first, or choose another time)")
            return False
        self._keys = sorted(others + [(t, self._keys[index][1])], key=lambda key: key[0])
        self._keys_changed(select=t)
        return True

    def delete_key(self, index):
        """Delete key ``index``; the last key cannot go (message). Returns True if deleted."""
        index = self._checked_index(index, "delete_key")
        if len(self._keys) == 1:
            self.message = "delete key: this is the only key; an animation needs at least one"
            return False
        self._key_message = ""
        del self._keys[index]
        self._keys_changed(select=self._keys[min(index, len(self._keys) - 1)][0])
        return True

    def _checked_index(self, index, what):
        if not isinstance(index, (int, np.integer)) or not 0 <= index < len(self._keys):
            raise ValueError(f"{what}: index must be a key's index in [0, {len(self._keys)}), got {index!r}")
        return int(index)

    def _index_of(self, t):
        return next(i for i, (key_time, _) in enumerate(self._keys) if key_time == t)

    def _key_at(self, t):
        """The index of the key at time ``t`` (rounded as key times are), or None."""
        t = round(float(t), TIME_DIGITS)
        return next((i for i, (key_time, _) in enumerate(self._keys) if key_time == t), None)

    def _label_add_button(self):
        """ "add key", or "replace key" where the time slider is on a key."""
        occupied = self._key_at(self.time) is not None
        self.add_button.description = "replace key" if occupied else "add key"
        self.add_button.tooltip = ("replace the key at this time by the pose of the sliders" if occupied
                                   else "a key at the current time, from the pose sliders")

    def _move_selected(self):
        if self.key_list.value is None:
            self.message = "move key: select a key in the list first"
            return
        self.move_key(self.key_list.value, self.key_time.value)

    def _delete_selected(self):
        if self.key_list.value is None:
            self.message = "delete key: select a key in the list first"
            return
        self.delete_key(self.key_list.value)

    def _key_selected(self, change):
        if self._quiet or change["new"] is None:
            return
        t = self._keys[change["new"]][0]
        with self._silently():
            self.key_time.value = t
        self.time_slider.value = min(t, self.time_slider.max)   # poses the rig at the key

    def _keys_changed(self, select=None):
        """After any change of the keys: the list, the timeline, the curve, the pose."""
        end = max(MIN_TIMELINE, self._keys[-1][0], float(self.rig.duration))
        with self._silently():
            self.time_slider.max = end
            self.play.max = max(int(round(end * self.fps)), 1)
            self.key_list.options = [(f"{i}: t = {t:.2f} s", i) for i, (t, _) in enumerate(self._keys)]
            self.key_list.value = None if select is None else self._index_of(select)
        self.redraw()
        self._show_time()

    # --- interpolating --------------------------------------------------------------------

    @property
    def time(self) -> float:
        """The time (seconds) the slider shows."""
        return float(self.time_slider.value)

    def _call(self, bone_keys, t):
        """``(value (3,), None)`` or ``(None, message)`` from the chosen interpolation."""
        name = self.method.value
        function = self.interpolations[name]
        extra = (self.tension.value, self.continuity.value, self.bias.value) if name == TCB else ()
        if isinstance(function, str):
            value, error = try_call(function, bone_keys, float(t), *extra)
        else:
            try:
                value, error = function(bone_keys, float(t), *extra), None
            except NotImplementedError as problem:
                value, error = None, f"{name}: {problem or 'not written yet'}"
            except Exception as problem:  # noqa: BLE001 - a student's bug must not kill the widget
                value, error = None, f"{name} raised {type(problem).__name__}: {problem}"
        if error is None:
            value, error = checked_array(value, (3,), f"the result of {name}")
        return value, error

    def _too_few_keys(self):
        if len(self._keys) >= 2:
            return ""
        return (f"{self.method.value} needs at least 2 keys to make a curve, there is "
                f"{len(self._keys)}: add a key (the pose holds still meanwhile)")

    def bone_keys(self, bone):
        """Bone ``bone``'s keys ``[(t, (3,) angles), ...]``, what the interpolations get."""
        return [(t, pose[3 * bone:3 * bone + 3].copy()) for t, pose in self._keys]

    def angles_at(self, t):
        """All (3m,) angles at time ``t`` with the chosen interpolation.

        With fewer than 2 keys, or where the interpolation fails, a bone
        holds the first key's angles; the reason goes into ``message``.
        """
        held = self._keys[0][1].copy()
        problem = self._too_few_keys()
        if problem:
            self._frame_message = problem
            self._update_message()
            return held
        angles, messages = held, []
        for b in range(self._m):
            value, error = self._call(self.bone_keys(b), t)
            if error is None:
                angles[3 * b:3 * b + 3] = value
            elif error not in messages:
                messages.append(error)
        if messages:   # one line per failure: the consequence goes on the last
            messages[-1] += " — bones it could not interpolate hold the first key's pose"
        self._frame_message = "\n".join(messages)
        self._update_message()
        return angles

    def curve(self, bone=None, angle=None, samples=CURVE_SAMPLES):
        """The plotted curve: ``(times, values)`` of angle ``angle`` of ``bone``
        over the timeline (NaN from the first time the interpolation fails), and the message."""
        bone = self.curve_bone.value if bone is None else bone
        angle = self.curve_angle.value if angle is None else angle
        times = np.linspace(0.0, float(self.time_slider.max), samples)
        keys = self.bone_keys(bone)
        problem = self._too_few_keys()
        if problem:
            return times, np.full(samples, keys[0][1][angle]), problem
        values = np.full(samples, np.nan)
        message = ""
        for s, t in enumerate(times):
            value, error = self._call(keys, t)
            if error is None:
                values[s] = value[angle]
            else:
                message = error
                break
        return times, values, message

    def _update_message(self):
        # the curve and the current frame often fail for the same reason: say it once
        lines = "\n".join([self._key_message, self._curve_message, self._frame_message]).splitlines()
        self.message = "\n".join(dict.fromkeys(line for line in lines if line))

    # --- drawing -------------------------------------------------------------------------

    def redraw(self):
        """Recompute the curve and the dots and redraw the plot."""
        self._tcb_box.layout.display = None if self.method.value == TCB else "none"
        bone, angle = self.curve_bone.value, self.curve_angle.value
        self.curve_times, self.curve_values, self._curve_message = self.curve(bone, angle)
        self.key_times = np.array([t for t, _ in self._keys])
        self.key_values = np.array([pose[3 * bone + angle] for _, pose in self._keys])
        self._update_message()
        self._draw_plot(bone, angle)

    def _draw_plot(self, bone, angle):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        if self._figure is None:
            self._figure = Figure(figsize=(6.4, 2.6), dpi=80)
            FigureCanvasAgg(self._figure)
            self._axes = self._figure.add_subplot()
            self._figure.subplots_adjust(left=0.12, right=0.98, top=0.9, bottom=0.2)
            self.curve_line, = self._axes.plot([], [], color="tab:blue")
            self.key_dots, = self._axes.plot([], [], "o", color="k")
            self._axes.set_xlabel("time (s)")
        self.curve_line.set_data(self.curve_times, self.curve_values)
        self.key_dots.set_data(self.key_times, self.key_values)
        self._axes.set_title(f"{self.method.value}: bone {bone}, {ANGLE_NAMES[angle]}", fontsize=10)
        self._axes.set_ylabel("degrees")
        self._axes.relim()
        self._axes.autoscale_view()
        self._axes.set_xlim(0, float(self.time_slider.max))
        png = io.BytesIO()
        self._figure.savefig(png, format="png")
        self.plot_png = png.getvalue()
        # Replace the Output's one output, whole: it syncs to the browser from
        # any callback, with no flicker, and needs no running IPython.
        self.plot.outputs = ({"output_type": "display_data", "metadata": {},
                              "data": {"image/png": base64.b64encode(self.plot_png).decode("ascii"),
                                       "text/plain": f"<curve of bone {bone}, {ANGLE_NAMES[angle]}>"}},)

    # --- time --------------------------------------------------------------------------

    def _interpolation_changed(self):
        self.redraw()
        self._show_time()

    def _show_time(self):
        """Pose the view (and the pose sliders) at the current time."""
        self._label_add_button()
        angles = self.angles_at(self.time)
        self.pose_sliders.set_angles(angles, notify=False)
        if self.view is not None:
            self.view.show_pose(angles)
        self.frame_angles = angles

    def _pose_moved(self, angles):
        """A pose slider moved: show that pose (what "add key" would store)."""
        if self.view is not None:
            if self.pose_sliders.showing_rest:
                self.view.show_rest()
            else:
                self.view.show_pose(angles)

    def _frame_ticked(self, change):
        if self._quiet:
            return
        self._key_message = ""      # a new time: the note on the last key is stale
        with self._silently():
            self.time_slider.value = min(change["new"] / self.fps, self.time_slider.max)
        self._show_time()

    def _time_moved(self, change):
        if self._quiet:
            return
        self._key_message = ""
        with self._silently():
            self.play.value = int(round(change["new"] * self.fps))
        self._show_time()

    def sample(self, fps=None):
        """The animation sampled at ``fps`` (default the editor's) from 0 to
        the last key: an (n, 3m) array of angles, e.g. for ``export_gif``."""
        fps = self.fps if fps is None else fps
        end = self._keys[-1][0]
        times = np.linspace(0.0, end, max(int(round(end * fps)), 1) + 1)
        return np.array([self.angles_at(t) for t in times])

    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)
