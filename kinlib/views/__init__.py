"""3D views and widgets shared by the notebooks and the lecturer's demo.

Every piece calls the student's functions through ``kinlib.workbook``
(``solution`` / ``try_call``), so what you see is your own code at work; a
function that is not written yet shows a message naming its notebook, and
the view keeps going.

RigView
    The rig in 3D (pythreejs): skin coloured by weights, bone pyramids,
    effectors and IK targets. ``show_pose(A)``, ``show_rest()``,
    ``set_targets(points)``, ``message``.
PoseSliders
    Three sliders per bone within its joint limits, a bone list, FK/rest
    toggle, Reset; calls ``on_change(angles)``.
KeyframePlayer
    Play / scrub a rig's keyframe animation with your Catmull-Rom
    interpolation (or linear, to compare); calls ``on_frame(angles)``.
KeyframeEditor
    Add, move and delete whole-pose keys, choose the interpolation (TCB
    sliders for Kochanek-Bartels) and watch an angle's curve; poses a RigView.
IKTargets
    Move IK targets with sliders or drag them with the mouse; calls
    ``on_move(targets)``.
rig_demo, animation_demo, euler_demo, ik_demo
    RigView + PoseSliders, RigView + KeyframePlayer, a canonical bone turned
    by Euler-angle sliders, IK targets solved by the student's descent.
"""
from .colours import palette, weight_colours
from .demos import animation_demo, euler_demo, ik_demo, rig_demo
from .ik_targets import IKTargets
from .keyframe_editor import KeyframeEditor
from .keyframe_player import KeyframePlayer, linear_interpolation
from .pose_sliders import PoseSliders, slider_range
from .posing import set_angles
from .rig_view import RigView

__all__ = ["RigView", "PoseSliders", "KeyframePlayer", "IKTargets", "rig_demo", "euler_demo", "ik_demo",
           "KeyframeEditor", "animation_demo", "linear_interpolation", "palette", "weight_colours",
           "set_angles", "slider_range"]
