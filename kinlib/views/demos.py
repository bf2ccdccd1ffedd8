"""Ready-made demos: a view wired to sliders, or to the keyframe player.

::

    import kinlib
    from kinlib.views import rig_demo
    rig_demo(kinlib.bundled_rig("hand"))       # last line of a cell shows it
"""
from __future__ import annotations

import ipywidgets as widgets

from .keyframe_player import KeyframePlayer
from .pose_sliders import PoseSliders
from .rig_view import RigView


def rig_demo(rig, **view_options):
    """A RigView posed by PoseSliders.

    Parameters
    ----------
    rig : kinlib.Rig
    **view_options
        Passed to ``RigView`` (``show_mesh``, ``colour``, ``width``, ``height``, ...).

    Returns
    -------
    ipywidgets.VBox
        The view above the sliders (and an LBS / DQS switch when the rig has
        weights). ``.view``, ``.sliders`` and ``.skinning`` are the RigView,
        PoseSliders and the switch, for poking at them from code.
    """
    view = RigView(rig, **view_options)

    def show(angles):
        if sliders.showing_rest:
            view.show_rest()
        else:
            view.show_pose(angles)

    sliders = PoseSliders(rig, on_change=show)
    skinning = widgets.ToggleButtons(options=[("linear blend (yours)", "lbs"),
                                              ("dual quaternion", "dqs")],
                                     value=view.skinning, description="skinning")

    def switch(change):
        view.skinning = change["new"]
        sliders.refresh()

    skinning.observe(switch, names="value")
    sliders.refresh()
    parts = [view.widget, sliders.widget] + ([skinning] if rig.W is not None else [])
    demo = widgets.VBox(parts)
    demo.view, demo.sliders, demo.skinning = view, sliders, skinning
    return demo


def animation_demo(rig, interpolate="catmull_rom_interpolation", **view_options):
    """A RigView driven by a KeyframePlayer.

    Parameters
    ----------
    rig : kinlib.Rig
    interpolate : str
        The assignment function the player uses (besides "linear").
    **view_options
        Passed to ``RigView``.

    Returns
    -------
    ipywidgets.VBox
        The view above the player; ``.view`` and ``.player`` are the pieces.
    """
    view = RigView(rig, **view_options)
    player = KeyframePlayer(rig, on_frame=view.show_pose, interpolate=interpolate)
    player.refresh()
    demo = widgets.VBox([view.widget, player.widget])
    demo.view, demo.player = view, player
    return demo


def canonical_bone_rig(length: float = 1.0):
    """A rig of one bone in its canonical frame (tail at 0, tip at (length, 0, 0)),
    with no mesh: for looking at Euler angles on their own."""
    import numpy as np

    from ..bone import Bone
    from ..rig import Rig

    corners = length * np.array([[x, y, z] for x in (-0.2, 1.2) for y in (-0.6, 0.6) for z in (-0.6, 0.6)])
    return Rig(V=corners, F=np.zeros((0, 3), dtype=int),
               skeleton=[Bone(length=length, weight_index=0)],
               ik_constraints=[0], name="canonical bone")


def euler_demo(**view_options):
    """A canonical bone turned by the student's ``euler_angles_to_transform``.

    Three sliders (θ1 twist, θ2 bend, θ3 twist, degrees). Needs no other
    function: the bone's pose is the rotation itself. Returns a VBox with
    ``.view`` and ``.sliders`` (the three FloatSliders).
    """
    import numpy as np

    from ..workbook import try_call
    from ..checked_array import checked_array

    rig = canonical_bone_rig()
    view = RigView(rig, show_mesh=False, **view_options)
    names = ("θ1 (twist)", "θ2 (bend)", "θ3 (twist)")
    sliders = [widgets.FloatSlider(value=0.0, min=-180, max=180, step=1, description=name,
                                   continuous_update=True) for name in names]

    def show(_=None):
        xzx = [s.value for s in sliders]
        E, error = try_call("euler_angles_to_transform", xzx)
        if error is None:
            E, error = checked_array(E, (4, 4), "the result of euler_angles_to_transform")
        if error is not None:
            view.show_rest()
            view.message = error
            return
        view._draw(E[None], None, (E @ [rig.skeleton[0].length, 0, 0, 1])[:3][None])
        view.message = f"R = Rx({xzx[2]:g}°) Rz({xzx[1]:g}°) Rx({xzx[0]:g}°)"

    for slider in sliders:
        slider.add_class("kin-pose-slider")   # a hook for the browser tests
        slider.observe(show, names="value")
    show()
    demo = widgets.VBox([view.widget, *sliders])
    demo.view, demo.sliders = view, sliders
    return demo


def ik_demo(rig, iterations: int = 5, **view_options):
    """Drag IK targets; every move runs the student's solver from the current pose.

    Uses the student's ``end_effectors_objective_and_gradient`` and
    ``projected_gradient_descent`` (``iterations`` per move, changeable with
    the slider). Returns a VBox with ``.view``, ``.targets`` (IKTargets),
    ``.angles`` (current pose), ``.energy_label`` and ``.history``: every
    pose shown, first the start, as (3m,) arrays; record a session with
    ``kinlib.export_gif.export_gif(rig, demo.history, "ik.gif")``.
    """
    import numpy as np

    from ..workbook import try_call
    from .ik_targets import IKTargets

    view = RigView(rig, **view_options)
    state = {"angles": np.zeros(3 * len(rig.skeleton))}
    steps = widgets.IntSlider(value=iterations, min=1, max=100, description="iterations")
    energy_label = widgets.HTML()

    def solve(targets):
        view.set_targets(targets)
        b = rig.ik_constraints
        functions, error = try_call("end_effectors_objective_and_gradient", rig.skeleton, b,
                                    np.asarray(targets, dtype=float).reshape(-1))
        if error is None:
            f, grad_f, proj_z = functions
            z, error = try_call("projected_gradient_descent", f, grad_f, proj_z, steps.value,
                                state["angles"].copy())
        if error is not None:
            view.message = error
            return
        try:
            z = np.asarray(z, dtype=float).reshape(state["angles"].shape)
            state["angles"] = z
            energy_label.value = f"energy E = {f(z):.3e}"
        except (TypeError, ValueError) as problem:
            view.message = f"projected_gradient_descent returned something unusable: {problem}"
            return
        view.show_pose(z)
        demo.angles = z
        demo.history.append(z.copy())

    view.show_pose(state["angles"])
    targets = IKTargets(rig, view, on_move=solve)
    demo = widgets.VBox([view.widget, energy_label, steps, targets.widget])
    demo.view, demo.targets, demo.angles, demo.energy_label = view, targets, state["angles"], energy_label
    demo.history = [state["angles"].copy()]
    return demo
