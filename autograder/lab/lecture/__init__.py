"""The lecturer's live demo page (``make demo``: Voila on notebooks/demo/lecture.ipynb).

::

    from autograder.lab.lecture import lecture_app
    lecture_app()                       # or lecture_app("path/to/course-rigs")

One widget for a projector (``style``: 20 px text, the window filled, each
tab's picture beside a panel of controls that can be hidden, and then the
picture takes the whole screen): a header (title, rig menu, a "controls"
toggle, floor grid and axes), an intro line, and four tabs, rebuilt when
another rig is chosen. The menu lists our bundled rigs, then every rig of the
course-data folder (the argument, else ``$KINLIB_COURSE_DATA``, else
``../shared/course-data`` beside the repository if it exists); a rig that
cannot be read is listed with the reason, one without weights gets computed
ones (``rig_menu.read_with_weights``, cached). Bones have names
(``bone_names``); each tab opens on the first bone that can move.

Pose
    ``kinlib.views.rig_demo``: sliders per bone, and the LBS / DQS switch
    when the rig has weights; on the tentacle a "candy wrapper" preset.
Keyframes
    ``kinlib.views.animation_demo``: Play, time slider, Catmull-Rom or linear.
IK
    ``ik_tab``: press on a blue ring (a target) and drag it (a press elsewhere turns
    the camera); the newest target is solved in a worker thread by a few
    warm-started Levenberg-Marquardt iterations (or Gauss-Newton, or
    projected gradient descent) and drawn; the status line gives the
    distance still to go. A rig without IK effectors gets its leaf bones.
Race
    ``race_tab``: projected gradient descent, Gauss-Newton,
    Levenberg-Marquardt and IPOPT from the rest pose to the IK tab's targets,
    each within the iterations and seconds set; a table, "out of reach" when
    no solver gets there, and the energy curves (SVG).

``serve`` starts it: ``make demo`` (Voila, preheated kernel) and
``make demo-lab`` (JupyterLab without nbgrader's menus).

DOM hooks for browser tests (CSS classes set with ``add_class``; stable):

======================  ======================================================
class                   on
======================  ======================================================
``kin-app``             the page (its CSS is scoped to it; ``kin-hide-controls``
                        added while the controls are hidden)
``kin-header``          the header line (title, menu, toggles); always shown
``kin-title``           the page's title in the header
``kin-intro``           the intro line under the header (hidden with the controls)
``kin-rig-select``      the rig Dropdown
``kin-show-controls``   the "controls" ToggleButton of the header
``kin-message``         the HTML under it (notes, unreadable rigs)
``kin-picture``,        each tab's picture and its controls column
``kin-controls``
``kin-tabs``            the Tab (children: Pose, Keyframes, IK, Race)
``kin-view``            the box of each tab's picture (``RigView.widget``: the
                        pythreejs Renderer above its message), in Pose,
                        Keyframes and IK
``kin-pose-slider``     every angle slider of the Pose tab
``kin-play``            the Play widget of the Keyframes tab
``kin-marker-legend``   the IK tab's legend naming the markers by shape
``kin-ik-status``       the IK tab's status HTML; its text starts with
                        ``distance <number>`` (fixed-point: the largest
                        effector-to-target distance, in the rig's units)
``kin-twist-preset``    the tentacle's candy-wrapper Button (Pose tab)
``kin-race``            the Race button
``kin-race-note``       the Race tab's note; starts with the rig's name
``kin-race-progress``   which solver runs; "race done in <s> s" at the end
``kin-race-plot``       the HTML holding the curves' ``<svg>``
``kin-race-result``     the box with the race's table and curves; hidden
                        (``display: none``) until the first race
======================  ======================================================
"""
from .ik_tab import ik_tab
from .lecture_app import lecture_app
from .race_tab import race_tab
from .rig_menu import RigEntry, course_data_folder, rig_menu

__all__ = ["lecture_app", "ik_tab", "race_tab", "rig_menu", "course_data_folder", "RigEntry"]
# Also here: style (the projector CSS), latest_only (newest-value worker), bone_names, serve.
