"""Where the course's own rigs are: the one definition of the course-data folder.

The course gives three rigs (robot-arm, ikea-lamp, chimpanzee-hand) that may
not be copied into the repository or into what students get. They are read
from ``$KINLIB_COURSE_DATA`` when it is set, else from ``../shared/course-data``
beside the repository. The grader's cases (``cases.common.COURSE_DATA``), the
golden outputs, the Gradescope bundle, the lecture's rig menu and the tests
all take the folder from here; where it does not exist, the course rigs are
left out (the grader's cases, the Gradescope bundle) or their tests skip.
"""
from __future__ import annotations

import os
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
ENVIRONMENT_VARIABLE = "KINLIB_COURSE_DATA"
DEFAULT_COURSE_DATA = REPO.parent / "shared" / "course-data"
"""The folder used when ``$KINLIB_COURSE_DATA`` is not set (it may not exist)."""


def course_data_path() -> Path:
    """``$KINLIB_COURSE_DATA`` if set, else ``DEFAULT_COURSE_DATA``; the folder may not exist."""
    return Path(os.environ.get(ENVIRONMENT_VARIABLE, DEFAULT_COURSE_DATA))
