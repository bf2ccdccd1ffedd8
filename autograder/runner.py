"""Run one function of an untrusted submission in a sandboxed child process.

The child (``autograder/sandbox/child.py``) sees only the Python
installation, numpy, ``kinlib``, its own two modules and the submission.
Where Debian's ``bubblewrap`` is installed the child runs in it: no network,
a read-only system, its own /tmp, its own process tree, an empty
environment, and none of the reference, golden files, other submissions or
grader state in view. Elsewhere it runs with the resource limits alone, and
``sandbox_description()`` says so.

Limits, in every mode: CPU seconds, address space, size of files written,
wall time per case and for loading; printed output is cut to a few KB per
case. A case that hangs or crashes the child costs that case; the child is
started again for the cases after it.
"""
from __future__ import annotations

import json
import os
import resource
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from .sandbox.protocol import MAX_MESSAGE_BYTES, decode, encode

PACKAGE = Path(__file__).resolve().parent
KINLIB = PACKAGE.parent / "kinlib"
CHILD_PACKAGE = PACKAGE / "sandbox"


@dataclass(frozen=True)
class Limits:
    case_seconds: float = 5.0         # wall time of one case (the reference needs < 0.5 s)
    function_seconds: float = 20.0    # after a time-out, no new child past this
    load_seconds: float = 20.0        # wall time to start and import the submission
    cpu_seconds: int = 120            # CPU time of one child (all its cases)
    memory_bytes: int = 2 * 2**30     # address space of the child
    file_bytes: int = 16 * 2**20      # largest file the child may write
    processes: int = 64               # RLIMIT_NPROC (not enforced for root; see notes)


def bubblewrap() -> str | None:
    """Path of bwrap if it is installed and works here, else None."""
    path = shutil.which("bwrap")
    if path is None:
        return None
    probe = subprocess.run([path, "--ro-bind", "/", "/", "--unshare-all", "true"],
                           capture_output=True, timeout=20)
    return path if probe.returncode == 0 else None


_BWRAP = "unknown"


def sandbox_mode() -> str:
    """'bubblewrap' or 'limits-only'."""
    global _BWRAP
    if _BWRAP == "unknown":
        _BWRAP = bubblewrap() if os.environ.get("KIN_SANDBOX", "auto") != "limits-only" else None
    return "bubblewrap" if _BWRAP else "limits-only"


def sandbox_description() -> str:
    if sandbox_mode() == "bubblewrap":
        return ("submissions run in bubblewrap: no network, read-only system, "
                "no view of the reference or other files, plus resource limits")
    return ("bubblewrap not available: submissions run with resource limits only "
            "(they could read files this user can read; install bubblewrap)")


def _child_environment(python_path: str) -> dict:
    env = {"PATH": "/usr/bin:/bin", "HOME": "/tmp", "PYTHONPATH": python_path,
           "PYTHONDONTWRITEBYTECODE": "1", "PYTHONHASHSEED": "0", "MPLBACKEND": "Agg",
           "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
           "LANG": "C.UTF-8"}
    for name in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE"):  # needed on some CPUs
        if name in os.environ:
            env[name] = os.environ[name]
    return env


def _bwrap_command(submission: Path, fds) -> list[str]:
    command = [_BWRAP, "--unshare-all", "--die-with-parent", "--clearenv",
               "--ro-bind", "/usr", "/usr", "--proc", "/proc", "--dev", "/dev",
               "--tmpfs", "/tmp", "--chdir", "/tmp"]
    for name in ("lib", "lib64", "bin", "sbin"):
        top = Path("/") / name
        if top.is_symlink():
            command += ["--symlink", os.readlink(top), str(top)]
        elif top.is_dir():
            command += ["--ro-bind", str(top), str(top)]
    for prefix in sorted({sys.base_prefix, sys.prefix}):
        command += ["--ro-bind", prefix, prefix]
    command += ["--ro-bind", str(KINLIB), "/sandbox/lib/kinlib",
                "--ro-bind", str(CHILD_PACKAGE), "/sandbox/lib/grader_child",
                "--ro-bind", str(submission), "/sandbox/submission.py"]
    for key, value in _child_environment("/sandbox/lib").items():
        command += ["--setenv", key, value]
    return command + [sys.executable, "-s", "-m", "grader_child.child", *map(str, fds)]


def _set_limits(limits: Limits):
    def apply():
        os.setsid()
        for kind, value in ((resource.RLIMIT_CPU, limits.cpu_seconds),
                            (resource.RLIMIT_AS, limits.memory_bytes),
                            (resource.RLIMIT_FSIZE, limits.file_bytes),
                            (resource.RLIMIT_NPROC, limits.processes),
                            (resource.RLIMIT_CORE, 0)):
            resource.setrlimit(kind, (value, value))
    return apply


class ChildGone(Exception):
    """The child exited, was killed, or broke the protocol."""


class CaseTimeout(Exception):
    pass


class Child:
    """One sandboxed child process and its two pipes."""

    def __init__(self, submission: Path, limits: Limits, staging: Path):
        to_child_r, self._to_child = os.pipe()
        self._from_child, from_child_w = os.pipe()
        fds = (to_child_r, from_child_w)
        if sandbox_mode() == "bubblewrap":
            command, env = _bwrap_command(submission, fds), None
            source = "/sandbox/submission.py"
        else:
            command = [sys.executable, "-s", "-m", "grader_child.child", *map(str, fds)]
            env, source = _child_environment(str(staging)), str(submission)
        self.source = source
        self._stderr = tempfile.TemporaryFile()
        self.process = subprocess.Popen(
            command, env=env, pass_fds=fds, stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL, stderr=self._stderr, cwd=tempfile.gettempdir(),
            preexec_fn=_set_limits(limits), close_fds=True)
        os.close(to_child_r)
        os.close(from_child_w)
        self._pending = b""

    def send(self, message: dict):
        data = json.dumps(message, allow_nan=True).encode() + b"\n"
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(self._to_child, view):]
        except (BrokenPipeError, OSError):
            raise ChildGone(self.exit_description()) from None

    def receive(self, deadline: float) -> dict:
        while b"\n" not in self._pending:
            timeout = deadline - time.monotonic()
            if timeout <= 0:
                raise CaseTimeout()
            ready, _, _ = select.select([self._from_child], [], [], timeout)
            if not ready:
                continue
            chunk = os.read(self._from_child, 1 << 20)
            if not chunk:
                raise ChildGone(self.exit_description())
            self._pending += chunk
            if len(self._pending) > MAX_MESSAGE_BYTES:
                raise ChildGone("sent a message larger than 64 MB")
        line, self._pending = self._pending.split(b"\n", 1)
        try:
            message = json.loads(line)
        except ValueError:
            raise ChildGone("sent something that is not a grader message") from None
        if not isinstance(message, dict) or "type" not in message:
            raise ChildGone("sent something that is not a grader message")
        return message

    def exit_description(self) -> str:
        try:
            code = self.process.wait(timeout=2)
        except subprocess.TimeoutExpired:
            return "stopped answering"
        if code < 0:
            name = signal.Signals(-code).name
            hint = {"SIGXCPU": " (CPU time limit)", "SIGKILL": " (killed)",
                    "SIGSEGV": " (crashed)"}.get(name, "")
            return f"the process was ended by {name}{hint}"
        return f"the process exited with code {code}"

    def stderr_tail(self, size=2000) -> str:
        self._stderr.seek(0, os.SEEK_END)
        length = self._stderr.tell()
        self._stderr.seek(max(0, length - size))
        return self._stderr.read().decode(errors="replace")

    def kill(self):
        try:
            os.killpg(self.process.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        try:
            self.process.kill()
        except ProcessLookupError:
            pass
        self.process.wait()
        for fd in (self._to_child, self._from_child):
            try:
                os.close(fd)
            except OSError:
                pass
        self._stderr.close()


@dataclass
class CaseRun:
    """What came back for one case: a value, an error, or a failure to run."""
    case_id: str
    reply: dict | None = None       # the child's "result" message
    error: str | None = None        # why there is no result
    output: str = ""
    seconds: float = 0.0


@dataclass
class FunctionRun:
    function: str
    runs: dict = field(default_factory=dict)   # case id -> CaseRun
    problem: str | None = None                 # load error, missing function


class Callables:
    """The grader-side functions a child may call: references and callbacks."""

    def __init__(self, references: dict, callbacks: dict):
        self.functions = {f"reference:{name}": f for name, f in references.items()}
        self.functions.update(callbacks)

    def register(self, function) -> str:
        key = f"grader:{len(self.functions)}"
        self.functions[key] = function
        return key


def _serve_call(child: Child, message: dict, callables: Callables, deadline: float):
    """Run one function the child asked for and send back its value."""
    def child_callable(key):
        if key in callables.functions:
            return callables.functions[key]
        return lambda *args: _call_child(child, key, args, callables, deadline)

    try:
        function = callables.functions[message["id"]]
    except (KeyError, TypeError):
        child.send({"type": "raise", "message": f"no such grader function {message.get('id')!r}"})
        return
    try:
        value = function(*decode(message["args"], child_callable))
        child.send({"type": "return", "value": encode(value, callables.register)})
    except (ChildGone, CaseTimeout):
        raise
    except Exception as error:  # noqa: BLE001 - the child's own arguments made it fail
        child.send({"type": "raise", "message": f"{type(error).__name__}: {error}"[:500]})


def _call_child(child, key, args, callables, deadline):
    child.send({"type": "call", "id": key, "args": encode(list(args), callables.register)})
    while True:
        message = child.receive(deadline)
        if message["type"] == "return":
            return decode(message["value"])
        if message["type"] == "raise":
            raise RuntimeError(f"a function of the submission raised {message['message']}")
        if message["type"] == "call":
            _serve_call(child, message, callables, deadline)
        else:
            raise ChildGone(f"sent {message['type']!r} while answering a call")


def run_function(submission: Path, function: str, cases: list[dict], references: dict,
                 callbacks_for, limits: Limits = Limits(), staging: Path | None = None
                 ) -> FunctionRun:
    """Run ``cases`` of ``function`` from ``submission`` in sandboxed children.

    ``references`` maps the names of the other assignment functions to the
    reference versions the child may call; ``callbacks_for(case)`` gives the
    grader-side callables a case's arguments refer to (by id).
    """
    result = FunctionRun(function)
    remaining = list(cases)
    own_staging = staging is None
    if own_staging:
        staging = Path(tempfile.mkdtemp(prefix="kin-grader-"))
        (staging / "kinlib").symlink_to(KINLIB)
        (staging / "grader_child").symlink_to(CHILD_PACKAGE)
    start = time.monotonic()
    try:
        while remaining:
            if result.runs and time.monotonic() - start > limits.function_seconds:
                for case in remaining:  # a hanging function does not get 5 s per case
                    result.runs[case["id"]] = CaseRun(
                        case["id"], error=f"not run: {function} used up its "
                        f"{limits.function_seconds:g} s of wall time on earlier cases")
                break
            child = Child(submission, limits, staging)
            try:
                remaining = _run_in_child(child, function, remaining, references,
                                          callbacks_for, limits, result)
            finally:
                child.kill()
            if result.problem:
                break
    finally:
        if own_staging:
            shutil.rmtree(staging, ignore_errors=True)
    return result


def _run_in_child(child, function, cases, references, callbacks_for, limits, result):
    """Run cases until done or the child dies; return the cases not yet run."""
    proxies = sorted(references)
    child.send({"type": "job", "source": child.source, "function": function,
                "proxies": proxies, "cases": [{k: v for k, v in c.items() if k != "grader"}
                                              for c in cases]})
    try:
        message = child.receive(time.monotonic() + limits.load_seconds)
    except CaseTimeout:
        result.problem = f"loading the submission took longer than {limits.load_seconds:g} s"
        return []
    except ChildGone as gone:
        result.problem = f"loading the submission failed: {gone}"
        return []
    if message["type"] == "load_error":
        result.problem = (f"loading the submission raised {message.get('message')}\n"
                          f"{str(message.get('traceback', ''))[-1500:]}")
        return []
    if message["type"] == "missing":
        result.problem = f"the submission does not define {function}()"
        return []
    for index, case in enumerate(cases):
        run = CaseRun(case["id"])
        result.runs[case["id"]] = run
        start = time.monotonic()
        deadline = start + limits.case_seconds
        callables = Callables(references, callbacks_for(case))
        try:
            while True:
                message = child.receive(deadline)
                kind = message["type"]
                if kind == "call":
                    _serve_call(child, message, callables, deadline)
                elif kind == "start":
                    continue
                elif kind in ("result", "error"):
                    if message.get("case") != case["id"]:
                        raise ChildGone("answered for another case")
                    run.output = str(message.get("output", ""))
                    if kind == "result":
                        run.reply = message
                    else:
                        run.error = (f"raised {message.get('message')}\n"
                                     f"{str(message.get('traceback', ''))[-1200:]}")
                    break
                else:
                    raise ChildGone(f"sent {kind!r} in the middle of a case")
        except CaseTimeout:
            run.error = f"took longer than {limits.case_seconds:g} s (wall time limit)"
            run.seconds = time.monotonic() - start
            return cases[index + 1:]
        except ChildGone as gone:
            run.error = f"the grader lost the submission: {gone}"
            run.seconds = time.monotonic() - start
            return cases[index + 1:]
        run.seconds = time.monotonic() - start
    return []
