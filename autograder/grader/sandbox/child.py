"""The grading child: loads one submission and runs one function's cases.

Started by ``autograder.grader.runner`` inside the sandbox as
``python -m grader_child.child READ_FD WRITE_FD``. It receives one job
(the submission's path, the function to grade and its cases), runs each
case and sends back what the function returned. It judges nothing: the
grader compares the answers with the reference on its own side.

While one function is graded, the assignment functions it builds on
(``job["proxies"]``: ``autograder.reference.BUILDS_ON``) are replaced by
proxies that ask the grader to run the reference version (so a bug costs
points only where it is); the others stay the submission's own, so none can
answer for the function graded. Callables passed to the function (the energy
``f`` of a line search, say) are proxies too. A proxy the submission passes on
to a served function goes back as the grader's own id (``Link.register``):
the grader then calls its own function directly, which is what the proxy
would have done, one round trip through this process sooner. The grader
accepts its own ids as callables from the child anyway (``runner._serve_call``),
so this gives a hostile child nothing it could not already send.
"""
import os
import signal
import sys
import tempfile
import traceback

import numpy as np

from kinlib.serialize import arrays_in

from .fast_decode import decode   # kinlib.serialize.decode, faster for the grader's Bones
from .fast_encode import encode   # kinlib.serialize.encode, faster for arrays and Bones
from .protocol import Channel

OUTPUT_LIMIT = 4000          # characters of printed output kept per case
TRACEBACK_LIMIT = 3000


class CappedWriter:
    """A stand-in for sys.stdout / sys.stderr that keeps only the start."""

    def __init__(self):
        self.text, self.dropped = [], 0
        self.size = 0

    def write(self, text):
        text = str(text)
        room = OUTPUT_LIMIT - self.size
        if room > 0:
            self.text.append(text[:room])
            self.size += min(room, len(text))
        self.dropped += max(0, len(text) - max(room, 0))
        return len(text)

    def flush(self):
        pass

    def take(self) -> str:
        kept = "".join(self.text)
        if self.dropped:
            kept += f"\n[... {self.dropped} more characters of output dropped]"
        self.text, self.dropped, self.size = [], 0, 0
        return kept


class Remote:
    """Calls a function that lives in the grader (a reference or a callback)."""

    def __init__(self, link, remote_id: str):
        self._link, self._id = link, remote_id
        self.__name__ = remote_id.split(":")[-1]

    def __call__(self, *args):
        return self._link.call(self._id, args)

    def __repr__(self):
        return f"<grader function {self.__name__}>"


class Link:
    """Request/answer over the channel; answers the grader's nested calls."""

    def __init__(self, channel):
        self.channel = channel
        self.local = {}   # callables the child passed to the grader, by id

    def register(self, function) -> str:
        """The id the grader calls ``function`` by: a grader function's own id (a proxy
        passed on, such as the energy ``f`` a projected gradient descent hands to the
        served line search, is then called where it lives, without a round trip
        through this process per call), else a new ``child:N``."""
        if type(function) is Remote and function._link is self:
            return function._id
        key = f"child:{len(self.local)}"
        self.local[key] = function
        return key

    def callable_for(self, key):
        """Our own function if ``key`` is one we sent, else a proxy to the grader's."""
        return self.local.get(key) or Remote(self, key)

    def call(self, remote_id, args):
        self.channel.send({"type": "call", "id": remote_id,
                           "args": encode(list(args), self.register)})
        while True:
            message = self.channel.receive()
            if message["type"] == "return":
                return decode(message["value"], self.callable_for)
            if message["type"] == "raise":
                raise RuntimeError(message["message"])
            if message["type"] == "call":  # the grader calls one of ours
                self.answer(message)

    def answer(self, message):
        try:
            function = self.local[message["id"]]
            value = function(*decode(message["args"], self.callable_for))
            self.channel.send({"type": "return", "value": encode(value, self.register)})
        except Exception as error:  # noqa: BLE001 - reported, not hidden
            self.channel.send({"type": "raise", "message": _one_line(error)})


def _one_line(error) -> str:
    return f"{type(error).__name__}: {error}"[:500]


def _snapshot(value):
    """Bytes of everything in ``value`` that a function might mutate."""
    parts = []
    for array in arrays_in(value):
        parts.append(np.ndarray.tobytes(array))
    if isinstance(value, (list, tuple)):
        for item in value:
            for name in ("parent_index", "weight_index", "length"):
                if hasattr(item, name):
                    parts.append(repr(getattr(item, name)).encode())
            if isinstance(item, (list, tuple)):
                parts.append(_snapshot(item))
    return b"|".join(parts)


def _shares_memory_with(result, args, before) -> bool:
    """Does writing into the result's arrays change the arguments?"""
    for array in arrays_in(result):
        if array.flags.writeable and array.size:
            array[...] = array + 1
    return _snapshot(args) != before


def load_submission(path: str, starting=None):
    """Load the submission's statements one by one (see autograder/grader/submission.py).

    Returns the namespace and the failures: ``{"where", "line", "defines",
    "message", "traceback"}`` for each statement that raised. A statement
    that fails costs only what it defines; the others still load.
    ``starting(index)``, if given, is called before each statement runs
    (its index in the file), and ``starting(None)`` after the last: the
    grader learns from it which statement was running when loading ran out
    of time (and leaves that one out for the next children).
    """
    import json
    import types
    with open(path, encoding="utf-8") as file:
        statements = json.load(file)
    module = types.ModuleType("submission")
    module.__dict__["__file__"] = "submission.py"
    sys.modules["submission"] = module
    failures = []
    for index, statement in enumerate(statements):
        if starting is not None:
            starting(index)
        # blank lines first, so that tracebacks give the line within the cell
        code = "\n" * (int(statement["line"]) - 1) + statement["code"]
        try:
            exec(compile(code, statement["where"], "exec"), module.__dict__)
        except BaseException as error:  # noqa: BLE001 - SystemExit too: it is the submission's
            failures.append({"where": statement["where"], "line": statement["line"],
                             "defines": statement["defines"], "message": _one_line(error),
                             "traceback": traceback.format_exc()[-TRACEBACK_LIMIT:]})
    if starting is not None:
        starting(None)
    return module.__dict__, failures


def install_proxies(namespace, link, names):
    """Point the other assignment functions at the grader's reference."""
    import kinlib.assignment as stubs
    for name in names:
        proxy = Remote(link, f"reference:{name}")
        namespace[name] = proxy
        setattr(stubs, name, proxy)


def run_case(function, case, link):
    """Call ``function`` on one case's payload (``Case.payload``); the result message's fields.

    ``inputs_changed``, and ``result`` or (for a case with a probe) ``probe`` and
    ``inputs_changed_by_callables``; ``shares_input`` when the case asks
    (``ask_shares_input``). The grader decodes them into a ``Reply``.
    """
    args = decode(case["args"], link.callable_for)
    before = _snapshot(args)
    result = function(*args)
    reply = {"inputs_changed": _snapshot(args) != before}
    probe = case.get("probe")
    if probe is not None:  # the function returns callables: evaluate them here
        reply["probe"] = {}
        for index, name in enumerate(probe["names"]):
            values = []
            for point in decode(probe["points"]):
                point_before = np.ndarray.tobytes(point)
                values.append(encode(result[index](point.copy() if probe.get("copy") else point)))
                if np.ndarray.tobytes(point) != point_before:
                    reply["probe"].setdefault("mutated", []).append(name)
            reply["probe"][name] = values
        reply["inputs_changed_by_callables"] = _snapshot(args) != before
    else:
        reply["result"] = encode(result)
        if case.get("ask_shares_input"):
            reply["shares_input"] = _shares_memory_with(result, args, before)
    return reply


def main(read_fd: int, write_fd: int):
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # over the file-size limit: EFBIG, not death
    channel = Channel(read_fd, write_fd)
    link = Link(channel)
    job = channel.receive()
    writer = CappedWriter()
    sys.stdout = sys.stderr = writer
    os.environ["KINLIB_ANSWERS"] = tempfile.mkdtemp()   # where @student saves: nowhere that matters
    try:   # the proxies come after loading: no statement runs with them in place
        namespace, failures = load_submission(
            job["source"], lambda index: channel.send({"type": "loading", "statement": index}))
    except BaseException as error:  # noqa: BLE001 - an unreadable statements file
        channel.send({"type": "load_error", "message": _one_line(error),
                      "traceback": traceback.format_exc()[-TRACEBACK_LIMIT:],
                      "output": writer.take()})
        return
    function = namespace.get(job["function"])
    if not callable(function):
        own = [f for f in failures if job["function"] in f["defines"]]
        if own:   # the statement that defines it raised: say where, once
            channel.send({"type": "load_error", "where": own[-1]["where"],
                          "message": own[-1]["message"], "traceback": own[-1]["traceback"],
                          "output": writer.take()})
        else:
            channel.send({"type": "missing", "output": writer.take()})
        return
    origin = str(getattr(function, "__module__", "") or "")
    if (origin == "kinlib" or origin.startswith("kinlib.")) \
            and not origin.startswith("kinlib.assignment"):   # a re-export is not an answer (a stub says where to write one)
        channel.send({"type": "load_error", "where": "the submission",
                      "message": f"{job['function']} is kinlib's own "
                                 f"{origin}.{getattr(function, '__name__', '?')}, not an answer",
                      "traceback": "", "output": writer.take()})
        return
    install_proxies(namespace, link, job["proxies"])
    channel.send({"type": "loaded", "output": writer.take(),
                  "failures": [{k: f[k] for k in ("where", "line", "message")} for f in failures]})
    for case in job["cases"]:
        channel.send({"type": "start", "case": case["id"]})
        try:
            # the type first: the grader names a message over its caps by its first bytes
            reply = {"type": "result", "case": case["id"], **run_case(function, case, link)}
        except BaseException as error:  # noqa: BLE001 - SystemExit, KeyboardInterrupt too
            reply = {"type": "error", "case": case["id"], "message": _one_line(error),
                     "traceback": traceback.format_exc()[-TRACEBACK_LIMIT:]}
        reply["output"] = writer.take()
        channel.send(reply)
    channel.send({"type": "done"})


if __name__ == "__main__":
    try:
        main(int(sys.argv[1]), int(sys.argv[2]))
    finally:
        sys.stdout.flush()
    os._exit(0)
