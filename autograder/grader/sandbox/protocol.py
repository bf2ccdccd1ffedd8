"""Messages between the grader and the sandboxed child: JSON lines, no pickle.

The values inside messages use kinlib's JSON encoding (``kinlib.serialize``:
arrays, Bones, tuples and callables by id).
"""
import json

from kinlib.serialize import BONE_FIELDS, Unencodable, decode, encode  # noqa: F401 - re-exported

MAX_MESSAGE_BYTES = 64 * 2**20   # one line; larger ones are refused


class Channel:
    """Newline-delimited JSON over a pair of file descriptors."""

    def __init__(self, read_fd: int, write_fd: int):
        self._reader = open(read_fd, "rb", buffering=0, closefd=False)
        self._writer = open(write_fd, "wb", buffering=0, closefd=False)
        self._pending = bytearray()   # (+= on bytes would copy the whole buffer per chunk)

    def send(self, message: dict):
        data = json.dumps(message, allow_nan=True).encode() + b"\n"
        view = memoryview(data)
        while view:
            written = self._writer.write(view)
            view = view[written:]

    def receive(self) -> dict:
        """The next message; raises EOFError when the other side is gone."""
        scanned = 0   # bytes of _pending known to hold no newline: search only what is new
        while (end := self._pending.find(b"\n", scanned)) < 0:
            scanned = len(self._pending)
            chunk = self._reader.read(1 << 20)
            if not chunk:
                raise EOFError("the other side closed the channel")
            self._pending += chunk
            if len(self._pending) > MAX_MESSAGE_BYTES:
                raise ValueError("message too large")
        line = bytes(self._pending[:end])
        del self._pending[:end + 1]
        message = json.loads(line)
        if not isinstance(message, dict):
            raise ValueError("message is not a JSON object")
        return message

    def fileno(self) -> int:
        return self._reader.fileno()

    def has_buffered(self) -> bool:
        return b"\n" in self._pending
