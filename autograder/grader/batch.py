"""What a batch of submissions needs besides grading: names, a lock, safe writes.

* ``output_names`` — one folder name per submission under ``--out``: the
  shortest tail of its path relative to the batch's common folder that is
  its own (``alice.ipynb`` is ``alice``; ``a/dup.py`` and ``b/dup.py`` become
  ``a-dup`` and ``b-dup``), made of
  letters, digits, ``_`` and ``-`` only (never ``..``, never a path), and
  made unique in a way that does not depend on the order given (``-2``,
  ``-3`` … in the order of the submissions' full paths).
* ``BatchLock`` — one grader at a time per ``--out`` (an flock on ``.lock``).
* ``write_atomically`` — a file is written to a temporary name and renamed,
  so a killed run leaves either the old file or the new one, never half.
* ``grader_version`` — a fingerprint of the grader's code, stored in each
  results.json, so ``--resume`` re-grades what an older grader marked.
* ``die_with_parent`` — a pool worker's initializer: the worker is killed
  when the grader dies (kill -9 included), instead of grading on, orphaned.
"""
from __future__ import annotations

import ctypes
import fcntl
import hashlib
import os
import re
import signal
import tempfile
from functools import lru_cache
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1]   # autograder/: grader, distribute, lab and reference
SAFE = re.compile(r"[^A-Za-z0-9_-]+")


def _common_folder(paths: list[Path]) -> Path:
    parents = [p.resolve().parent for p in paths]
    return Path(os.path.commonpath(parents)) if parents else Path(".")


def _safe(text: str) -> str:
    return SAFE.sub("_", text).strip("_-") or "submission"


def output_names(paths: list[Path], by_student: bool = False) -> list[str]:
    """A unique, safe folder name for each submission (see the module's docstring).

    The name is the shortest tail of the submission's path (relative to the
    batch's common folder, without ``.py``/``.ipynb``) that no other
    submission shares: ``alice.ipynb`` -> ``alice``, ``a/dup.py`` and
    ``b/dup.py`` -> ``a-dup`` and ``b-dup``. With ``by_student`` each path is
    one student's folder (or file) and its own name is the name.
    """
    root = _common_folder(paths)
    parts = []
    for path in paths:
        resolved = path.resolve()
        relative = resolved.relative_to(root).parts if resolved != root else (resolved.name,)
        relative = relative[-1:] if by_student or not relative else relative
        last = relative[-1]
        if resolved.suffix in (".py", ".ipynb") and not resolved.is_dir():
            last = last[:-len(resolved.suffix)]
        parts.append([*relative[:-1], last])
    depth = [1] * len(paths)
    while True:   # lengthen the tails that clash, while they can grow
        tails = ["-".join(p[-d:]) for p, d in zip(parts, depth)]
        grow = [k for k, tail in enumerate(tails) if tails.count(tail) > 1 and depth[k] < len(parts[k])]
        if not grow:
            break
        for k in grow:
            depth[k] += 1
    wanted = [_safe(tail) for tail in tails]
    names = [""] * len(paths)
    taken = set()
    for index in sorted(range(len(paths)), key=lambda k: (wanted[k], str(paths[k].resolve()))):
        name, count = wanted[index], 1
        while name in taken:
            count += 1
            name = f"{wanted[index]}-{count}"
        taken.add(name)
        names[index] = name
    return names


class BatchLock:
    """``with BatchLock(out):`` — raises BlockingIOError if another grader holds ``out``."""

    def __init__(self, out: Path):
        self.path = Path(out) / ".lock"
        self._file = None

    def __enter__(self):
        self._file = open(self.path, "a")
        try:
            fcntl.flock(self._file, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._file.close()
            raise
        return self

    def __exit__(self, *exc):
        fcntl.flock(self._file, fcntl.LOCK_UN)
        self._file.close()


def write_atomically(path: Path, text: str):
    """Write ``text`` to ``path`` by a temporary file in the same folder and a rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    descriptor, temporary = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(descriptor, "w", encoding="utf-8", newline="") as file:
            file.write(text)
            file.flush()
            os.fsync(file.fileno())
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


@lru_cache(maxsize=None)
def grader_version() -> str:
    """12 hex digits of a hash over the grader's and kinlib's Python sources and data."""
    digest = hashlib.sha256()
    for top in (PACKAGE, PACKAGE.parent / "kinlib"):
        for path in sorted(top.rglob("*")):
            if path.suffix in (".py", ".json", ".npz") and "__pycache__" not in path.parts \
                    and path.is_file():
                digest.update(str(path.relative_to(top.parent)).encode())
                digest.update(path.read_bytes())
    return digest.hexdigest()[:12]


def submission_digest(path: Path) -> str:
    """sha256 of what was handed in: a file's bytes, or every file under a folder
    (relative path and bytes, in sorted order; caches left out). --resume keeps a
    result only while this is unchanged, so a file edited since it was graded is
    graded again even where its name, size and time stayed the same."""
    digest = hashlib.sha256()
    path = Path(path)
    files = [path] if path.is_file() else sorted(
        p for p in path.rglob("*") if p.is_file() and "__pycache__" not in p.parts)
    for file in files:
        digest.update(str(file.relative_to(path) if file != path else file.name).encode() + b"\0")
        try:
            digest.update(file.read_bytes())
        except OSError as error:   # unreadable: its error is part of what was graded
            digest.update(f"unreadable: {error.strerror}".encode())
        digest.update(b"\0")
    return digest.hexdigest()


PR_SET_PDEATHSIG = 1


def die_with_parent(parent: int):
    """Ask Linux to SIGKILL this process when its parent (pid ``parent``) dies."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
    except (OSError, AttributeError):
        pass
    if os.getppid() != parent:   # it died before the request: go too
        os._exit(1)
