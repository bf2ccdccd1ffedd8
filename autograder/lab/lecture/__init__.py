"""The lecturer's live demo page (``make demo``: Voila on notebooks/demo/lecture.ipynb).

::

    from autograder.lab.lecture import lecture_app
    lecture_app()                       # or lecture_app("path/to/course-rigs")

One widget for a projector (``style``): a header (title, rig menu, a
"controls" toggle, floor grid and axes), an intro line and four tabs, rebuilt
when another rig is chosen: Pose (``kinlib.views.rig_demo``), Keyframes
(``kinlib.views.animation_demo``), IK (``ik_tab``) and Race (``race_tab``).
The menu lists the bundled rigs, then every rig of the course-data folder
(the argument, else ``$KINLIB_COURSE_DATA``, else ``../shared/course-data``).
``serve`` starts it (``make demo``, ``make demo-lab``).

The DOM hooks for browser tests (stable CSS classes set with ``add_class``)
are listed in docs/internals.md, section autograder/lab/lecture/__init__.py,
with the design notes.
"""
from .ik_tab import ik_tab
from .lecture_app import lecture_app
from .race_tab import race_tab
from .rig_menu import RigEntry, course_data_folder, rig_menu

__all__ = ["lecture_app", "ik_tab", "race_tab", "rig_menu", "course_data_folder", "RigEntry"]
# Also here: style (the projector CSS), latest_only (newest-value worker), bone_names, serve.
