"""The lecturer's live demo page (``make demo``: Voila on notebooks/demo/lecture.ipynb).

::

    from autograder.lecture import lecture_app
    lecture_app()                       # or lecture_app("path/to/course-rigs")

One widget: a rig menu (our bundled rigs, then every rig of the course-data
folder: the argument, else ``$KINLIB_COURSE_DATA``, else ``../shared/course-data``
beside the repository if it exists; a rig that cannot be read is listed with
the reason) and four tabs, rebuilt when another rig is chosen:

Pose
    ``kinlib.views.rig_demo``: sliders per bone, and the LBS / DQS switch
    when the rig has weights.
Keyframes
    ``kinlib.views.animation_demo``: Play, time slider, Catmull-Rom or linear.
IK
    ``ik_tab``: drag the targets (or move their sliders); each move runs a few
    warm-started Levenberg-Marquardt iterations (or Gauss-Newton, or projected
    gradient descent) from ``autograder.solvers``; the status line gives the
    distance still to go.
Race
    ``race_tab``: projected gradient descent, Gauss-Newton,
    Levenberg-Marquardt and IPOPT from the rest pose to the IK tab's targets;
    a table and the energy-vs-iteration and energy-vs-time curves.

DOM hooks for browser tests (CSS classes set with ``add_class``; stable):

======================  ======================================================
class                   on
======================  ======================================================
``kin-rig-select``      the rig Dropdown
``kin-message``         the HTML under it (notes, unreadable rigs)
``kin-tabs``            the Tab (children: Pose, Keyframes, IK, Race)
``kin-view``            the box of each tab's picture (``RigView.widget``: the
                        pythreejs Renderer above its message), in Pose,
                        Keyframes and IK
``kin-pose-slider``     every angle slider of the Pose tab
``kin-play``            the Play widget of the Keyframes tab
``kin-ik-status``       the IK tab's status HTML; its text starts with
                        ``distance <number>`` (fixed-point: the largest
                        effector-to-target distance, in the rig's units)
``kin-race``            the Race button
``kin-race-result``     the box with the race's table and curves; hidden
                        (``display: none``) until the first race
======================  ======================================================
"""
from .ik_tab import ik_tab
from .lecture_app import lecture_app
from .race_tab import race_tab
from .rig_menu import RigEntry, course_data_folder, rig_menu

__all__ = ["lecture_app", "ik_tab", "race_tab", "rig_menu", "course_data_folder", "RigEntry"]
