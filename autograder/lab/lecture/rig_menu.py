"""rig_menu: the rigs the lecture page offers — ours, plus the course's when found.

::

    entries = rig_menu()                       # bundled rigs + ../shared/course-data
    entries = rig_menu("~/course/rigs")        # bundled rigs + every *.json there
    [e.label for e in entries]
"""
from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import kinlib

from ...course_rigs import ENVIRONMENT_VARIABLE, course_data_path

CACHE_VARIABLE = "KINLIB_CACHE"


def cache_folder() -> Path:
    """Where computed weights are kept: ``$KINLIB_CACHE``, else ``$XDG_CACHE_HOME/kinlib``,
    else ``~/.cache/kinlib``."""
    named = os.environ.get(CACHE_VARIABLE)
    if named:
        return Path(named).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "kinlib"


def read_with_weights(path: Path):
    """``read_rig(path)``; a rig whose file gives no weights gets computed ones
    (``weights="compute"``), kept in ``cache_folder()`` under a hash of the rig
    file and its mesh, so the next page load reads them back at once.

    Returns (rig, computed: bool).
    """
    rig = kinlib.read_rig(path, weights="optional")
    if rig.W is not None:
        return rig, False
    digest = hashlib.sha256(path.read_bytes())
    for other in sorted(path.parent.glob(path.stem + ".*")):
        if other != path and other.suffix.lower() in (".ply", ".obj", ".off", ".stl"):
            digest.update(other.read_bytes())
    cached = cache_folder() / f"weights-{path.stem}-{digest.hexdigest()[:16]}.npy"
    try:
        W = np.load(cached)
        if W.shape[0] == len(rig.V):
            rig.W = W
            return rig, True
    except (OSError, ValueError):
        pass
    rig = kinlib.read_rig(path, weights="compute")
    try:
        cached.parent.mkdir(parents=True, exist_ok=True)
        np.save(cached, rig.W)
    except OSError:                 # a read-only home: compute again next time
        pass
    return rig, True


@dataclass
class RigEntry:
    """One line of the rig menu.

    ``key`` is the menu value ("hand", or "course/robot-arm"); ``rig`` is the
    Rig, or None when it could not be read, and then ``error`` says why.
    """
    key: str
    label: str
    rig: object = None
    error: str = ""
    path: Path | None = None


def course_data_folder(course_data=None) -> tuple[Path | None, str]:
    """Where to look for the course's rigs, and a note for the page.

    Parameters
    ----------
    course_data : str or Path or None
        A folder given by the user. Without it, ``kinlib.course_data``'s rule:
        ``$KINLIB_COURSE_DATA``, else ``course-data/`` beside ``kinlib/``, else
        ``../shared/course-data`` beside the repository, if that exists.

    Returns
    -------
    (folder or None, note)
        ``note`` is '' when all is well, else why no folder is used (e.g. the
        environment variable names a folder that does not exist).

    Raises
    ------
    ValueError
        If ``course_data`` is given and is not a folder.
    """
    if course_data is not None:
        folder = Path(course_data).expanduser()
        if not folder.is_dir():
            raise ValueError(f"course_data: {str(folder)!r} is not a folder "
                             f"(give the folder that holds the course's rig .json files)")
        return folder, ""
    named = os.environ.get(ENVIRONMENT_VARIABLE)
    if named:
        folder = Path(named).expanduser()
        if not folder.is_dir():
            return None, (f"${ENVIRONMENT_VARIABLE} is {named!r}, which is not a folder: "
                          f"only our own rigs are offered")
        return folder, ""
    folder = course_data_path()
    return (folder, "") if folder.is_dir() else (None, "")


def rig_menu(course_data=None) -> tuple[list[RigEntry], str]:
    """The bundled rigs, then every rig file (``*.json``) of the course-data folder.

    Parameters
    ----------
    course_data : str or Path or None
        See ``course_data_folder``.

    Returns
    -------
    (entries, note)
        ``entries``: list of RigEntry, bundled first, course rigs by file name.
        A course rig that cannot be read is listed with ``error`` set (its
        label says "unreadable"). Course rigs without a weights file get
        computed weights (``read_with_weights``: cached). ``note``: ''
        or a sentence for the page (no folder, no rigs in it, ...).

    Raises
    ------
    ValueError
        If ``course_data`` is given and is not a folder.
    """
    entries = [RigEntry(key=name, label=f"{name} (ours)", rig=kinlib.bundled_rig(name))
               for name in kinlib.BUNDLED_RIGS]
    folder, note = course_data_folder(course_data)
    if folder is None:
        return entries, note
    paths = sorted(folder.glob("*.json"))
    if not paths:
        return entries, f"no rig files (*.json) in the course-data folder {str(folder)!r}"
    for path in paths:
        key = f"course/{path.stem}"
        try:
            rig, computed = read_with_weights(path)
        except Exception as error:     # a lecturer's folder may hold anything: list it, go on
            reason = str(error) if isinstance(error, ValueError) else f"{type(error).__name__}: {error}"
            entries.append(RigEntry(key=key, label=f"{path.stem} (course) — unreadable",
                                    error=reason, path=path))
            continue
        extra = ", weights computed" if computed else ""
        entries.append(RigEntry(key=key, label=f"{path.stem} (course{extra})", rig=rig, path=path))
    return entries, note
