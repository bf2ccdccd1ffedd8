"""The grader's side of one sandbox per submission: a zygote that forks a child per function.

A ``SubmissionSandbox`` (``submission_sandbox(statements, limits)``) starts
bubblewrap once per submission with the zygote (``sandbox/zygote.py``), which
imports numpy and kinlib once and forks a fresh child for each function;
``child(limits)`` is that child, a ``child_process.Child`` to the runner (the
same pipes, protocol, meters and limits). Each child still has a process and
a random uid of its own, the seccomp filter and RLIMIT_CPU, and is forked
before any code of the submission ran; the functions of one submission share
bubblewrap's namespaces, the /tmp size limit and the memory cgroup. When the
zygote fails, the sandbox is ended and the next function gets a new one.

Only where each child can have a uid of its own (the grader is root,
bubblewrap >= 0.5: ``available()``); elsewhere each function gets a sandbox
of its own.

Design notes: docs/internals.md, section autograder/grader/sandbox/forks.py.
"""
from __future__ import annotations

import contextlib
import dataclasses
import json
import os
import secrets
import select
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ..child_process import Child, _set_limits, end_process_group, exit_text
from ..cpu_meter import ProcessTreeClock
from . import bubblewrap, memory_cgroup
from .bubblewrap import (SANDBOX_UID_BASE, _bwrap_accepts, _bwrap_command, _child_environment,
                         compile_child_code)
from .limit_checks import LimitChecks

FORK_SECONDS = 30.0   # how long the zygote may take to start, fork or end a child
SANDBOX_CPU_SECONDS = 24 * 3600   # RLIMIT_CPU of the zygote; each child lowers its own


def submission_sandbox(statements: Path, limits):
    """The one sandbox a submission's functions are graded in (a ``SubmissionSandbox``: a
    child forked per function), where each child can have a uid of its own (``available``);
    else a context of None: each function's child starts a sandbox of its own."""
    if available():
        return SubmissionSandbox(statements, limits)
    return contextlib.nullcontext()


def available() -> bool:
    """Can submissions be graded with one sandbox each here (bubblewrap, a uid per child)?

    Not where a child's uid could not run this Python itself (a venv or pyenv under
    a folder closed to other users): the zygote, the sandbox's root, could, but a
    child would then fail on its first import; there each child starts as before,
    and fails at once with "permission denied" (``sandbox_check.cause_of``).
    """
    if bubblewrap.sandbox_mode() != "bubblewrap" or bubblewrap.sandbox_uid() is None:
        return False
    if not _children_can_run_python():
        return False
    return _bwrap_accepts(bubblewrap._BWRAP, "--perms", "1777", "--tmpfs", "/tmp")


def _children_can_run_python() -> bool:
    """Could another uid run this Python with numpy in the sandbox? bubblewrap binds
    sys.prefix and sys.base_prefix (the folders above them it makes open to all), so
    what counts is each folder from the bound prefix down to the interpreter, the
    standard library and numpy: each must let other users through."""
    import numpy

    prefixes = sorted({Path(sys.prefix), Path(sys.base_prefix)}, key=lambda p: len(p.parts), reverse=True)
    paths = [Path(os.path.abspath(sys.executable)), Path(sys.executable).resolve(),
             Path(os.__file__), Path(numpy.__file__)]
    for path in paths:
        prefix = next((p for p in prefixes if p == path or p in path.parents), None)
        if prefix is None:
            continue   # bound another way (/usr): not ours to judge
        folders = [folder for folder in path.parents if folder == prefix or prefix in folder.parents]
        try:
            if not path.stat().st_mode & 0o004 or any(not f.stat().st_mode & 0o001 for f in folders):
                return False
        except OSError:
            return False
    return True


class ZygoteGone(OSError):
    """The zygote did not answer as it should; the sandbox was ended."""


class SubmissionSandbox:
    """One bubblewrap sandbox for one submission's statements file, started when first used.

    ``starts`` counts the sandboxes started (1 for a submission where nothing
    went wrong). ``close()`` ends it.
    """

    def __init__(self, submission: Path, limits):
        self.submission, self.limits = Path(submission), limits
        self.process = None
        self.starts = 0

    def child(self, limits):
        """A new grading child forked in this sandbox (started first if needed)."""
        if self.process is None or self.process.poll() is not None:
            self._start()
        try:
            return ForkedChild(self, limits)
        except ZygoteGone as gone:   # with the zygote's last words
            tail = self.stderr_tail(1500).strip()
            self.close()
            raise ZygoteGone(f"{gone}" + (f"\n--- its stderr, last lines ---\n{tail}" if tail else "")) from None

    def _start(self):
        self.close()
        limits = dataclasses.replace(self.limits, cpu_seconds=SANDBOX_CPU_SECONDS)
        self.memory = memory_cgroup.create(limits.submission_memory_bytes, limits.processes)
        self.control, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_STREAM)
        compile_child_code()
        command = _bwrap_command(self.submission, (theirs.fileno(),), limits,
                                        memory_cgroup=self.memory is not None, zygote=True)
        self.stderr = tempfile.TemporaryFile()
        try:
            self.process = subprocess.Popen(
                self.memory.wrap(command) if self.memory else command,
                env=_child_environment("/sandbox/lib"), pass_fds=(theirs.fileno(),),
                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=self.stderr,
                cwd=tempfile.gettempdir(), preexec_fn=_set_limits(limits, True, self.memory),
                close_fds=True)
        except BaseException:
            if self.memory:
                self.memory.remove()
            self.memory = None
            raise
        finally:
            theirs.close()
        if self.memory:
            self.memory.started(self.process.pid)
        self.starts += 1
        self._pending = bytearray()

    def ask(self, message: dict, fds=()) -> dict:
        """Send the zygote a command (with ``fds``) and return its answer; ZygoteGone if none."""
        try:
            socket.send_fds(self.control, [json.dumps(message).encode() + b"\n"], list(fds))
            deadline = time.monotonic() + FORK_SECONDS
            while b"\n" not in self._pending:
                timeout = deadline - time.monotonic()
                if timeout <= 0 or not select.select([self.control], [], [], timeout)[0]:
                    raise ZygoteGone("the submission's sandbox stopped answering")
                data = self.control.recv(1 << 16)
                if not data:
                    raise ZygoteGone("the submission's sandbox ended")
                self._pending += data
            line, _, rest = bytes(self._pending).partition(b"\n")
            self._pending = bytearray(rest)
            answer = json.loads(line)
        except (OSError, ValueError) as error:
            if isinstance(error, ZygoteGone):
                raise
            raise ZygoteGone(f"the submission's sandbox failed: {error}") from None
        if not isinstance(answer, dict):
            raise ZygoteGone("the submission's sandbox answered nonsense")
        return answer

    def stderr_tail(self, size: int) -> str:
        self.stderr.seek(0, os.SEEK_END)
        length = self.stderr.tell()
        self.stderr.seek(max(0, length - size))
        return self.stderr.read().decode(errors="replace")

    def close(self):
        """End the sandbox and everything in it (nothing if it is not running)."""
        if self.process is None:
            return
        end_process_group(self.process)
        if self.memory:
            self.memory.remove()
        self.control.close()
        self.stderr.close()
        self.process = self.memory = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class ForkedChild(Child):
    """A grading child forked by the zygote: a ``child_process.Child`` without a sandbox of its own.

    ``kill`` asks the zygote to end the child's uid; the sandbox itself stays for
    the next function unless the zygote fails to answer or the memory limit was hit.
    """

    def __init__(self, sandbox: SubmissionSandbox, limits):
        self.sandbox, self.memory = sandbox, sandbox.memory
        to_child_r, self._to_child = os.pipe()
        self._from_child, from_child_w = os.pipe()
        self._marker = None
        self.uid = _sandbox_uid()
        sandbox.stderr.seek(0)   # this child's last words only (the last child was ended)
        sandbox.stderr.truncate()
        try:
            answer = sandbox.ask({"type": "fork", "uid": self.uid,
                                  "cpu_seconds": int(limits.cpu_seconds)},
                                 (to_child_r, from_child_w))
        except ZygoteGone:
            for fd in (self._to_child, self._from_child):
                os.close(fd)
            raise
        finally:
            os.close(to_child_r)
            os.close(from_child_w)
        if answer.get("type") != "forked":
            for fd in (self._to_child, self._from_child):
                os.close(fd)
            raise ZygoteGone(f"the submission's sandbox did not fork: {answer}")
        self.source = "/sandbox/submission.json"
        self.process = sandbox.process
        os.set_blocking(self._to_child, False)
        self._pending = bytearray()
        self.clock = SandboxClock(sandbox.process.pid, self.memory)   # the zygote waits meanwhile
        self.watch = None
        self.checks = LimitChecks()

    def exit_description(self) -> str:
        if self.memory and (exhausted := self.memory.exhausted()):
            return exhausted
        try:
            status = self.sandbox.ask({"type": "status"}).get("status")
        except ZygoteGone:
            status = None
        if not isinstance(status, int):
            return "stopped answering"
        return exit_text(os.waitstatus_to_exitcode(status))

    def stderr_tail(self, size=2000) -> str:
        return self.sandbox.stderr_tail(size)

    def kill(self):
        for fd in (self._to_child, self._from_child):
            try:
                os.close(fd)
            except OSError:
                pass
        if self.sandbox.process is None:
            return
        try:
            answer = self.sandbox.ask({"type": "end"})
            if answer.get("type") != "ended":
                raise ZygoteGone("the submission's sandbox did not end the child")
        except ZygoteGone:
            self.sandbox.close()
            return
        if self.memory and self.memory.exhausted():   # its count stays: a new cgroup next time
            self.sandbox.close()


class SandboxClock(ProcessTreeClock):
    """``cpu_meter.ProcessTreeClock`` of a sandbox whose processes all sit in one memory cgroup.

    The processes are found again every second; the cgroup lists them in one
    file (``memory_cgroup.SubmissionCgroup.pids``), where the parent clock
    reads the stat file of every process on the machine (some 150 files,
    3 ms, about twenty times per submission). Every process of the sandbox is
    in the cgroup: bubblewrap joins it before it execs, its descendants are
    born in it, and none can leave it (no capabilities, no /sys). Without a
    cgroup, or if it lists nothing, the parent's scan of /proc.
    """

    def __init__(self, root: int, memory):
        super().__init__(root)
        self.memory = memory

    def _rescan(self):
        pids = set(self.memory.pids()) if self.memory is not None else set()
        if not pids:
            super()._rescan()
            return
        self.pids = pids | {self.root}
        self._scanned = time.monotonic()


def _sandbox_uid() -> int:
    """A random uid of the children's range (``bubblewrap.SANDBOX_UID_BASE``), one per child."""
    return SANDBOX_UID_BASE + secrets.randbelow(2**29)
