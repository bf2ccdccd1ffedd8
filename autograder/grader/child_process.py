"""One grading child process: its start (bubblewrap or limits-only), pipes and end.

``Child`` starts the child (``sandbox/child.py``) with the resource limits
and, in limits-only mode, the confinement bubblewrap gives otherwise
(``_set_limits``); ``send``/``receive`` cross the pipes within a deadline and
the grader's caps (``sandbox/bounded_json.py``); ``kill`` ends the child, all
it started and its memory cgroup (``end_process_group``).
"""
from __future__ import annotations

import json
import os
import resource
import secrets
import select
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from .cpu_meter import CaseTimeout, ProcessTreeClock
from .limits import Limits
from .sandbox import memory_cgroup
from .sandbox.bounded_json import MessageRefused, check_size, parse_message
from .sandbox.bubblewrap import (_bwrap_command, _child_environment, _open_to_sandbox_uid,
                                 compile_child_code, sandbox_mode, sandbox_uid)
from .sandbox.confine import confine
from .sandbox.limit_checks import LimitChecks
from .sandbox.seccomp import grader_pids, seccomp_filter, seccomp_works

MARKER_VARIABLE = "KIN_GRADER_CHILD"   # limits-only: finds the child's descendants (see _kill_marked)
POLL_SECONDS = 0.05       # how often the grader reads the child's CPU time while it waits


def _set_limits(limits: Limits, own_uid: bool = True,
                memory: memory_cgroup.SubmissionCgroup | None = None):
    """The function run in the child between fork and exec: its own session
    (no signal to the grader's process group reaches it, nor does it share
    one), its memory cgroup (``memory``, joined while still root), the
    resource limits, and in limits-only mode the confinement that
    bubblewrap's grader_child.confine does otherwise: a uid of its own when
    the grader is root (SANDBOX_UID_BASE + the child's pid: unique among live
    children; ``own_uid`` False: it cannot reach its files as another user)
    and the seccomp filter, here also keeping kill() and the other signal
    senders from the grader's pid, its process group and -1."""
    confined = sandbox_mode() == "limits-only"
    base = sandbox_uid() if own_uid else None
    program = (seccomp_filter(grader_pids(), memory_cgroup=memory is not None)
               if confined and seccomp_works() else None)

    def apply():
        os.setsid()
        if memory is not None:
            memory.join()
        for kind, value in ((resource.RLIMIT_CPU, limits.cpu_seconds),
                            (resource.RLIMIT_AS, limits.memory_bytes),
                            (resource.RLIMIT_FSIZE, limits.file_bytes),
                            (resource.RLIMIT_NPROC, limits.processes),
                            (resource.RLIMIT_NOFILE, limits.open_files),
                            (resource.RLIMIT_CORE, 0)):
            resource.setrlimit(kind, (value, value))
        if confined:
            uid = -1 if base is None else base + os.getpid()
            confine(uid, uid, program or b"")
    return apply


class ChildGone(Exception):
    """The child exited, was killed, or broke the protocol."""


class MessageOverLimit(ChildGone):
    """A message over the grader's caps (sandbox/bounded_json.py); its text is the feedback."""


class Child:
    """One sandboxed child process and its two pipes.

    Where the grader can make one, the child and everything it starts are in a
    memory cgroup of their own (``memory``, ``sandbox/memory_cgroup.py``), which
    ``kill`` removes; else None, and the seccomp filter refuses memfd_create.
    """

    def __init__(self, submission: Path, limits: Limits, staging: Path):
        self.memory = memory_cgroup.create(limits.submission_memory_bytes, limits.processes)
        to_child_r, self._to_child = os.pipe()
        self._from_child, from_child_w = os.pipe()
        fds = (to_child_r, from_child_w)
        self._marker = None
        own_uid = True
        compile_child_code()
        if sandbox_mode() == "bubblewrap":
            command = _bwrap_command(submission, fds, limits, memory_cgroup=self.memory is not None)
            # bwrap itself gets a clean environment too: its process is pid 1 in
            # the sandbox, and the child can read /proc/1/environ (--clearenv
            # only cleans the child's own); with env=None it held the grader's.
            env = _child_environment("/sandbox/lib")
            source = "/sandbox/submission.json"
        else:
            command = [sys.executable, "-s", "-m", "grader_child.child", *map(str, fds)]
            env, source = _child_environment(str(staging)), str(submission)
            own_uid = sandbox_uid() is not None and _open_to_sandbox_uid(staging, submission)
            self._marker = secrets.token_hex(8)
            env[MARKER_VARIABLE] = self._marker
        self.source = source
        self._stderr = tempfile.TemporaryFile()
        try:
            self.process = subprocess.Popen(
                self.memory.wrap(command) if self.memory else command, env=env, pass_fds=fds,
                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=self._stderr,
                cwd=tempfile.gettempdir(), preexec_fn=_set_limits(limits, own_uid, self.memory),
                close_fds=True)
        except BaseException:
            if self.memory:
                self.memory.remove()
            raise
        if self.memory:
            self.memory.started(self.process.pid)
        os.close(to_child_r)
        os.close(from_child_w)
        # Non-blocking, so that send() can give up at a deadline: a child that
        # stops reading would otherwise hold the grader in os.write forever
        # once a large answer (a reference's result) fills the pipe.
        os.set_blocking(self._to_child, False)
        self._pending = bytearray()   # (+= on bytes would copy the whole buffer per chunk)
        self.clock = ProcessTreeClock(self.process.pid)
        self.watch = None   # called while waiting on the child: CaseMeter.check
        self.checks = LimitChecks()

    def _wait(self, deadline: float) -> float:
        """How long the next select may wait; CaseTimeout past ``deadline``, and
        CpuExhausted (from ``watch``) once the case's CPU budget is used up; ChildGone
        once the kernel killed a process of the child's cgroup for want of memory."""
        if self.checks.due():   # at most every 0.01 s (sandbox/limit_checks.py)
            if self.memory and (exhausted := self.memory.exhausted()):
                self.memory.kill_all()   # all of it, as memory.oom.group does on cgroup v2
                raise ChildGone(exhausted)
            if self.watch is not None:
                self.watch()
        timeout = deadline - time.monotonic()
        if timeout <= 0:
            raise CaseTimeout()
        return timeout if self.watch is None else min(timeout, POLL_SECONDS)

    def send(self, message: dict, deadline: float):
        data = json.dumps(message, allow_nan=True).encode() + b"\n"
        view = memoryview(data)
        while view:
            timeout = self._wait(deadline)
            _, writable, _ = select.select([], [self._to_child], [], timeout)
            if not writable:
                continue
            try:
                view = view[os.write(self._to_child, view):]
            except BlockingIOError:
                continue
            except OSError:   # BrokenPipeError and the like: the child is gone
                raise ChildGone(self.exit_description()) from None

    def receive(self, deadline: float) -> dict:
        """The child's next message, within the caps (sandbox/bounded_json.py: MessageOverLimit
        over one); its parse is the grader's work for the case, counted by the CaseMeter."""
        scanned = 0   # bytes of _pending known to hold no newline: search only what is new
        while (end := self._pending.find(b"\n", scanned)) < 0:
            try:
                check_size(len(self._pending), self._pending[:100])
            except MessageRefused as refused:
                self._pending.clear()
                raise MessageOverLimit(str(refused)) from None
            scanned = len(self._pending)
            timeout = self._wait(deadline)
            ready, _, _ = select.select([self._from_child], [], [], timeout)
            if not ready:
                continue
            chunk = os.read(self._from_child, 1 << 20)
            if not chunk:
                raise ChildGone(self.exit_description())
            self._pending += chunk
        line = self._pending[:end]   # (a bytearray: json reads it as it is, no second copy)
        del self._pending[:end + 1]
        try:
            message = parse_message(line)
        except MessageRefused as refused:
            raise MessageOverLimit(str(refused)) from None
        except ValueError:
            raise ChildGone("sent something that is not a grader message") from None
        if self.watch is not None and self.checks.due():
            self.watch()   # the parse was the case's work: past its budget, nothing is served
        if not isinstance(message, dict) or "type" not in message:
            raise ChildGone("sent something that is not a grader message")
        return message

    def exit_description(self) -> str:
        try:
            code = self.process.wait(timeout=2)
        except subprocess.TimeoutExpired:
            code = None
        if self.memory and (exhausted := self.memory.exhausted()):
            return exhausted   # the cgroup's OOM kill: the submission's memory, not a crash
        if code is None:
            return "stopped answering"
        return exit_text(code)

    def stderr_tail(self, size=2000) -> str:
        self._stderr.seek(0, os.SEEK_END)
        length = self._stderr.tell()
        self._stderr.seek(max(0, length - size))
        return self._stderr.read().decode(errors="replace")

    def kill(self):
        end_process_group(self.process)
        if self._marker:
            _kill_marked(self._marker)
        if self.memory:
            self.memory.remove()   # what is left in it, then the cgroup itself
        for fd in (self._to_child, self._from_child):
            try:
                os.close(fd)
            except OSError:
                pass
        self._stderr.close()


def end_process_group(process: subprocess.Popen):
    """SIGKILL ``process``, its process group (the child's own session: ``_set_limits``)
    and wait for it. Whatever left the group is the caller's: the pid namespace in
    bubblewrap, ``_kill_marked`` in limits-only mode, the zygote in ``sandbox/forks.py``."""
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    try:
        process.kill()
    except ProcessLookupError:
        pass
    process.wait()


def exit_text(code: int) -> str:
    """How a child's exit code (``Popen.returncode``: -N for signal N) is told."""
    if code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:  # real-time signals have no name: os.kill(pid, SIGRTMIN + 5)
            name = f"signal {-code}"
        hint = {"SIGXCPU": " (CPU time limit)", "SIGKILL": " (killed)",
                "SIGSEGV": " (crashed)"}.get(name, "")
        return f"the process was ended by {name}{hint}"
    return f"the process exited with code {code}"


def _kill_marked(marker: str, rounds: int = 5):
    """Limits-only mode: SIGKILL the child's descendants that left its process
    group (os.setsid(), a double fork), found by the marker in their
    environment. In bubblewrap the pid namespace ends them all instead.
    Best effort: a process that execs with a new environment is not found."""
    needle = f"{MARKER_VARIABLE}={marker}".encode()
    for _ in range(rounds):   # again, for processes forked while we looked
        found = False
        for entry in os.listdir("/proc"):
            if not entry.isdigit():
                continue
            try:
                with open(f"/proc/{entry}/environ", "rb") as file:
                    if needle in file.read().split(b"\0"):
                        os.kill(int(entry), signal.SIGKILL)
                        found = True
            except OSError:   # gone already, or not ours to read
                pass
        if not found:
            return

