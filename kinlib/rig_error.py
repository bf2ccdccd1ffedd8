"""RigError: the one error type for malformed rigs, skeletons and rig files,
and ``read_regular_file``, the one way rig readers open a file."""
from __future__ import annotations

import contextlib
import errno
import os
import stat
from pathlib import Path


class RigError(ValueError):
    """A rig, skeleton or rig file is malformed.

    The message names where: the file (when there is one), the field, and
    what was wrong, e.g.
    ``lamp.json: bones[3].rest_T: expected 4 rows of 4 numbers, got 3``.
    It is a ``ValueError``, so ``except ValueError`` catches it too.
    ``missing`` is True when the error is that a file does not exist.
    """

    def __init__(self, message: str = "", *, missing: bool = False):
        super().__init__(message)
        self.missing = missing


def file_label(path) -> str:
    """The name a message gives ``path``: its file name, or the whole path
    when it has none (``/``, ``..``)."""
    path = Path(path)
    return path.name if path.name not in ("", ".", "..") else str(path)


def read_regular_file(path, max_bytes: int, what: str = "file") -> bytes:
    """The bytes of ``path``, which must be a regular file of at most ``max_bytes``.

    A rig names its files, so they may be anything: a directory, a FIFO that
    blocks for ever, ``/dev/zero`` or ``/dev/urandom`` (that never end), a
    file of many GB. See ``open_regular_file``; the read stops at
    ``max_bytes`` + 1 bytes, so a file that grows while it is read is refused too.

    Raises
    ------
    RigError
        Naming the file: missing (then its ``missing`` attribute is True),
        unreadable, not a regular file, too large.
    """
    with open_regular_file(path, max_bytes, what) as file:
        try:
            data = file.read(max_bytes + 1)
        except OSError as error:
            raise RigError(f"{file_label(path)}: cannot read {what}: {error.strerror}") from None
    if len(data) > max_bytes:
        raise RigError(f"{file_label(path)}: {what} grew past {max_bytes} bytes while it was read")
    return data


@contextlib.contextmanager
def open_regular_file(path, max_bytes: int, what: str = "file"):
    """Open ``path`` for reading in binary, if it is a regular file of at most ``max_bytes``.

    The file is opened without blocking (a FIFO would wait for a writer for
    ever) and checked on the open descriptor with ``fstat``: a symlink is
    judged by what it points to, and nothing can be swapped in between the
    check and the read. Yields the open binary file.

    Raises
    ------
    RigError
        As ``read_regular_file``.
    """
    path = Path(path)
    label = file_label(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as error:
        if error.errno == errno.ENOENT:
            raise RigError(f"{label}: cannot read {what}: not found at {path}",
                           missing=True) from None
        raise RigError(f"{label}: cannot read {what}: {error.strerror}") from None
    try:   # checked before os.fdopen, which refuses a directory with an OSError of its own
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise RigError(f"{label}: {what} is {_kind(info.st_mode)}, not a regular file")
        if info.st_size > max_bytes:
            raise RigError(f"{label}: {what} has {info.st_size} bytes, more than the "
                           f"{max_bytes} a rig reader accepts")
        os.set_blocking(fd, True)
        file = os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise
    with file:
        yield file


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"
