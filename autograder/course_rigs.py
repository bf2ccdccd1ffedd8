"""Where the course rigs are, for the TA's side: kinlib's rule, not a second one.

"Course rigs" are the course's own three rigs (robot-arm, ikea-lamp,
chimpanzee-hand), which may not be copied into the repository; "course"
alone means the nbgrader course (``autograder.distribute.course``). The rule
that finds them is defined once, in ``kinlib.course_data`` (students'
notebooks import it by that name, so it keeps it; kinlib never imports
autograder): ``$KINLIB_COURSE_DATA`` when it is set, else ``course-data/``
beside ``kinlib/`` (a release built with ``make release COURSE_DATA=DIR``),
else ``../shared/course-data`` beside the repository. The grader's cases
(``cases.common.COURSE_DATA``), the golden outputs, the Gradescope bundle,
the lecture's rig menu and the tests all take the folder from here; where it
does not exist, the course rigs are left out (the grader's cases, the
Gradescope bundle) or their tests skip.
"""
from __future__ import annotations

from kinlib.course_data import (COURSE_RIGS, ENVIRONMENT_VARIABLE, SHARED_COURSE_DATA,
                                course_data_candidates, course_data_path)

DEFAULT_COURSE_RIGS = SHARED_COURSE_DATA
"""The shared folder beside the repository (it may not exist)."""

__all__ = ["COURSE_RIGS", "ENVIRONMENT_VARIABLE", "DEFAULT_COURSE_RIGS", "course_data_candidates",
           "course_data_path"]
