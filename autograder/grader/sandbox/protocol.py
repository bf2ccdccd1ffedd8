"""Messages between the grader and the sandboxed child: JSON lines, no pickle.

The values inside messages use kinlib's JSON encoding (``kinlib.serialize``:
arrays, Bones, tuples and callables by id).

What the child sends is capped (``MAX_MESSAGE_*``; the grader checks a line
against them before it parses it, ``bounded_json``). What the grader sends
is not: the grader is trusted, and the child's memory has its own limit.
"""
import json

from kinlib.serialize import BONE_FIELDS, Unencodable, decode, encode  # noqa: F401 - re-exported

# Caps on one message from the child, checked by bounded_json before json.loads builds
# anything: a hundred times the largest message grading the reference sends (the hand's
# skinned mesh, 134 KB and 7,922 values; 8 levels deep), and about 130 MB the most one
# message can make the grader hold. The numbers: docs/internals.md, "the message caps".
MAX_MESSAGE_BYTES = 16 * 2**20
MAX_MESSAGE_VALUES = 1_000_000
MAX_MESSAGE_DEPTH = 64       # levels of lists and objects; kinlib.serialize.decode recurses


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
        """The next message; raises EOFError when the other side is gone.

        Uncapped: in the child this reads the grader's messages (see the module docstring).
        """
        scanned = 0   # bytes of _pending known to hold no newline: search only what is new
        while (end := self._pending.find(b"\n", scanned)) < 0:
            scanned = len(self._pending)
            chunk = self._reader.read(1 << 20)
            if not chunk:
                raise EOFError("the other side closed the channel")
            self._pending += chunk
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
