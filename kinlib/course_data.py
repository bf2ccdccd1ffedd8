"""Where the course's own rigs are: the one rule, for students' notebooks and the grader.

The course gives three rigs (``COURSE_RIGS``) that may not be committed to the
repository. They are looked for, in this order:

1. the folder named by ``$KINLIB_COURSE_DATA``, when it is set (and not empty):
   then only there, so ``KINLIB_COURSE_DATA=none`` leaves them out;
2. ``course-data/`` beside ``kinlib/``: in a student release, where
   ``make release COURSE_DATA=DIR`` bundles them;
3. ``../shared/course-data`` beside the folder that holds ``kinlib/``: in the
   TA's checkout, the shared copy next to the repository.

``autograder.course_data`` uses this rule too (kinlib never imports autograder).
A notebook asks ``course_rig_file(name)`` and, when it is None, prints
``course_rig_missing(name)``: one line saying where it looked and what to set.
"""
from __future__ import annotations

import os
from pathlib import Path

ENVIRONMENT_VARIABLE = "KINLIB_COURSE_DATA"
COURSE_RIGS = ("robot-arm", "ikea-lamp", "chimpanzee-hand")
KINLIB_PARENT = Path(__file__).resolve().parents[1]
RELEASE_COURSE_DATA = KINLIB_PARENT / "course-data"
"""Where a release keeps the rigs it bundles (``make release COURSE_DATA=DIR``)."""
SHARED_COURSE_DATA = KINLIB_PARENT.parent / "shared" / "course-data"
"""The shared copy beside the repository (the TA's checkout, this project's tests)."""


def course_data_candidates(environ=None) -> list[Path]:
    """The folders looked in, in order (see the module's docstring).

    Parameters
    ----------
    environ : mapping or None
        The environment to read ``KINLIB_COURSE_DATA`` from (default ``os.environ``).

    Returns
    -------
    list of Path
        ``[$KINLIB_COURSE_DATA]`` when it is set, else
        ``[RELEASE_COURSE_DATA, SHARED_COURSE_DATA]``. They may not exist.
    """
    environ = os.environ if environ is None else environ
    named = environ.get(ENVIRONMENT_VARIABLE, "")
    if named:
        return [Path(named).expanduser()]
    return [RELEASE_COURSE_DATA, SHARED_COURSE_DATA]


def course_data_path(environ=None) -> Path:
    """The course-data folder: the first candidate that is a folder.

    Parameters
    ----------
    environ : mapping or None
        As in ``course_data_candidates``.

    Returns
    -------
    Path
        The first of ``course_data_candidates(environ)`` that is a folder; when
        none is, the last one (which does not exist: callers test ``is_dir()``).
    """
    candidates = course_data_candidates(environ)
    return next((folder for folder in candidates if folder.is_dir()), candidates[-1])


def course_rig_file(name: str, environ=None) -> Path | None:
    """The JSON file of course rig ``name``, or None where it is not found.

    Parameters
    ----------
    name : str
        One of ``COURSE_RIGS``, e.g. ``"chimpanzee-hand"``.
    environ : mapping or None
        As in ``course_data_candidates``.

    Returns
    -------
    Path or None
        ``FOLDER/NAME.json`` for the first candidate folder that has it.

    Raises
    ------
    ValueError
        If ``name`` is not one of ``COURSE_RIGS``.
    """
    if name not in COURSE_RIGS:
        raise ValueError(f"course_rig_file: name must be one of {COURSE_RIGS}, got {name!r}")
    return next((folder / f"{name}.json" for folder in course_data_candidates(environ)
                 if (folder / f"{name}.json").is_file()), None)


def course_rig_missing(name: str, environ=None) -> str:
    """One line for a notebook that did not find course rig ``name``: where it looked, what to set.

    Parameters
    ----------
    name : str
        The rig, e.g. ``"chimpanzee-hand"``.
    environ : mapping or None
        As in ``course_data_candidates``.

    Returns
    -------
    str
        e.g. ``the course rig chimpanzee-hand.json is not in $KINLIB_COURSE_DATA=/x; set
        KINLIB_COURSE_DATA to the folder that holds the course's rigs``.
    """
    environ = os.environ if environ is None else environ
    candidates = course_data_candidates(environ)
    if environ.get(ENVIRONMENT_VARIABLE, ""):
        where = f"${ENVIRONMENT_VARIABLE}={candidates[0]}"
    else:
        where = " nor in ".join(str(folder) for folder in candidates)
    return (f"the course rig {name}.json is not in {where}; to use it, set {ENVIRONMENT_VARIABLE} "
            f"to the folder that holds the course's rigs (or ask for a release with course-data/)")
