"""Messages between the grader and the sandboxed child: JSON lines, no pickle.

The values inside messages use kinlib's JSON encoding (``kinlib.serialize``:
arrays, Bones, tuples and callables by id).
"""
import json

import numpy as np

from kinlib.serialize import BONE_FIELDS, Unencodable, encode  # noqa: F401 - re-exported
from kinlib.serialize import decode as _decode

MAX_MESSAGE_BYTES = 64 * 2**20   # one line; larger ones are refused


def decode(value, make_callable=None):
    """``kinlib.serialize.decode``, refusing arrays whose dtype is not a plain number.

    The dtype of an ``__ndarray__`` is whatever the sender wrote: a forged
    answer naming ``"S1000000000"`` made the grader allocate 1 GB per entry
    (and "U..." or a structured dtype the same). encode() never sends
    anything but b, i, u, f, so nothing legitimate is refused.
    """
    pending = [value]
    while pending:   # iterative: the nesting may be as deep as JSON allows
        item = pending.pop()
        if isinstance(item, list):
            pending.extend(item)
        elif isinstance(item, dict):
            if "__ndarray__" in item:   # (its entries are numbers or fail to convert)
                _check_dtype(item.get("dtype", "float64"))
            else:
                pending.extend(item.values())
    return _decode(value, make_callable)


def _check_dtype(name):
    try:
        dtype = np.dtype(name) if isinstance(name, str) else None
    except TypeError:   # not a dtype at all
        dtype = None
    if dtype is None or dtype.kind not in "biuf" or dtype.itemsize > 16:
        raise ValueError(f"an array of dtype {str(name)[:40]!r}: only numbers cross")


class Channel:
    """Newline-delimited JSON over a pair of file descriptors."""

    def __init__(self, read_fd: int, write_fd: int):
        self._reader = open(read_fd, "rb", buffering=0, closefd=False)
        self._writer = open(write_fd, "wb", buffering=0, closefd=False)
        self._pending = b""

    def send(self, message: dict):
        data = json.dumps(message, allow_nan=True).encode() + b"\n"
        view = memoryview(data)
        while view:
            written = self._writer.write(view)
            view = view[written:]

    def receive(self) -> dict:
        """The next message; raises EOFError when the other side is gone."""
        while b"\n" not in self._pending:
            chunk = self._reader.read(1 << 20)
            if not chunk:
                raise EOFError("the other side closed the channel")
            self._pending += chunk
            if len(self._pending) > MAX_MESSAGE_BYTES:
                raise ValueError("message too large")
        line, self._pending = self._pending.split(b"\n", 1)
        message = json.loads(line)
        if not isinstance(message, dict):
            raise ValueError("message is not a JSON object")
        return message

    def fileno(self) -> int:
        return self._reader.fileno()

    def has_buffered(self) -> bool:
        return b"\n" in self._pending
