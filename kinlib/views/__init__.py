"""3D views and widgets shared by the notebooks and the lecturer's demo.

Every piece calls your functions through ``kinlib.workbook`` (``solution`` /
``try_call``), so what you see is your own code at work; a function that is
not written yet shows a message naming its notebook, and the view keeps going.

* ``RigView``: the rig in 3D (pythreejs): skin coloured by weights, bone
  pyramids, effectors, IK targets; ``show_pose(A)``, ``show_rest()``,
  ``set_targets(points)``, ``message``.
* ``PoseSliders``: three sliders per bone within its joint limits, a bone
  list, FK/rest toggle, Reset; calls ``on_change(angles)``.
* ``KeyframePlayer``: play / scrub a rig's keyframes with your Catmull-Rom
  interpolation (or linear); calls ``on_frame(angles)``.
* ``KeyframeEditor``: add, move and delete whole-pose keys, choose the
  interpolation, watch an angle's curve; poses a RigView.
* ``IKTargets``: move IK targets with sliders or the mouse; calls ``on_move(targets)``.
* ``rig_demo``, ``animation_demo``, ``euler_demo``, ``ik_demo``: RigView +
  PoseSliders, RigView + KeyframePlayer, a bone turned by Euler-angle
  sliders, IK targets solved by your descent.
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
