"""One sandbox per submission: a process that has imported numpy and kinlib, and forks a
grading child per function (``autograder.grader.sandbox.forks`` is the grader's side).

Started by the grader inside bubblewrap, under the seccomp filter, as

    python -m grader_child.confine -1 -1 FILTER -- python -m grader_child.zygote CONTROL_FD

It never runs a line of the submission. ``serve(control)`` answers JSON
messages on CONTROL_FD, a unix socket to the grader: ``fork`` (with the two
pipe descriptors; the fork lowers RLIMIT_CPU, becomes the given uid and runs
the grading child), ``end`` (the child is reaped, every process of its uid
ended and its files in /tmp and /dev/shm removed) and ``status``. Anything it
does not understand ends it, and with it the sandbox.

Design notes: docs/internals.md, section autograder/grader/sandbox/zygote.py.
"""
import gc
import json
import os
import runpy
import select
import shutil
import signal
import socket
import sys
import time

import numpy  # noqa: F401 - imported once here, inherited by every child
import kinlib  # noqa: F401
import kinlib.serialize  # noqa: F401

from . import child  # noqa: F401 - the harness's own imports, loaded once
from .confine import confine

POLL_SECONDS = 0.05
WRITABLE = ("/tmp", "/dev/shm")   # the only places a child can write (bubblewrap's tmpfs)
RLIMIT_CPU = 0   # resource.RLIMIT_CPU on Linux (resource is imported by the fork only)
EXIT_WAIT_SECONDS = 0.02   # at "end": how long a child that is exiting by itself may take


def _send(control: socket.socket, message: dict):
    control.sendall(json.dumps(message).encode() + b"\n")


def _receive(control: socket.socket, pending: bytearray):
    """The next command and the descriptors that came with it; None when the grader is gone."""
    fds = []
    while b"\n" not in pending:
        data, new_fds, _, _ = socket.recv_fds(control, 1 << 16, 4)
        fds += new_fds
        if not data:
            return None, fds
        pending += data
    line, _, rest = bytes(pending).partition(b"\n")
    pending[:] = rest
    return json.loads(line), fds


def _run_child(uid: int, cpu_seconds: int, read_fd: int, write_fd: int):
    """In the fork: confine as a child started by bubblewrap would be, then grade."""
    import resource
    os.closerange(3, min(read_fd, write_fd))
    os.closerange(max(read_fd, write_fd) + 1, 1 << 16)
    between = range(min(read_fd, write_fd) + 1, max(read_fd, write_fd))
    for fd in between:
        try:
            os.close(fd)
        except OSError:
            pass
    os.setsid()
    for number in range(1, signal.NSIG):   # the zygote's handlers are not the child's
        if number not in (signal.SIGKILL, signal.SIGSTOP):
            try:
                signal.signal(number, signal.SIG_DFL)
            except (OSError, ValueError):
                pass
    resource.setrlimit(resource.RLIMIT_CPU, (cpu_seconds, cpu_seconds))
    confine(uid, uid, b"")   # the seccomp filter is the zygote's, inherited
    # As ``python -m grader_child.child R W``: the harness runs as __main__, a module of
    # its own, so a submission that patches grader_child.child patches a copy it does not
    # run in (as in a child started on its own); its imports are already loaded here.
    sys.argv = ["grader_child.child", str(read_fd), str(write_fd)]
    sys.modules.pop("grader_child.child", None)   # imported afresh if the submission asks for it
    try:
        runpy.run_module("grader_child.child", run_name="__main__", alter_sys=True)
    finally:
        os._exit(0)


def _end_uid(uid: int):
    """SIGKILL every process of ``uid`` and remove its files in WRITABLE (a helper as ``uid``)."""
    helper = os.fork()
    if helper == 0:
        try:
            confine(uid, uid, b"")
            for _ in range(3):   # kill(-1) reaches every process of this uid but the helper
                os.kill(-1, signal.SIGKILL)
            for top in WRITABLE:
                for entry in os.scandir(top):
                    try:
                        if entry.stat(follow_symlinks=False).st_uid != uid:
                            continue
                        if entry.is_dir(follow_symlinks=False):
                            for folder, _, _ in os.walk(entry.path):   # its own: open them to remove
                                os.chmod(folder, 0o700)
                            shutil.rmtree(entry.path, ignore_errors=True)
                        else:
                            os.unlink(entry.path)
                    except OSError:
                        pass
        finally:
            os._exit(0)
    os.waitpid(helper, 0)


def _exit_status(fork: int, seconds: float):
    """The wait status of ``fork`` if it exits within ``seconds`` (it is reaped), else None."""
    end = time.monotonic() + seconds
    while True:
        done, status = os.waitpid(fork, os.WNOHANG)
        if done:
            return status
        if time.monotonic() >= end:
            return None
        time.sleep(0.001)


def serve(control: socket.socket):
    pending = bytearray()
    fork = uid = status = None
    while True:
        ready, _, _ = select.select([control], [], [], POLL_SECONDS if fork and status is None else None)
        if fork and status is None:
            done, wait_status = os.waitpid(fork, os.WNOHANG)
            if done:   # it exited by itself: end what it started, so that its pipes close
                status = wait_status
                _end_uid(uid)
        if not ready:
            continue
        message, fds = _receive(control, pending)
        if message is None:
            return
        kind = message.get("type")
        if kind == "fork" and fork is None and len(fds) == 2:
            uid, status = int(message["uid"]), None
            cpu_seconds = int(message["cpu_seconds"])
            fork = os.fork()
            if fork == 0:
                control.close()
                _run_child(uid, cpu_seconds, *fds)
            for fd in fds:
                os.close(fd)
            _send(control, {"type": "forked"})
        elif kind == "status" and fork is not None:
            end = time.monotonic() + 1.0
            while status is None and time.monotonic() < end:
                done, wait_status = os.waitpid(fork, os.WNOHANG)
                if done:
                    status = wait_status
                else:
                    time.sleep(0.01)
            _send(control, {"type": "status", "status": status})
        elif kind == "end" and fork is not None:
            if status is None:   # most children are exiting by themselves (after "done")
                status = _exit_status(fork, EXIT_WAIT_SECONDS)
            if status is None:   # still running: end it so that it can be reaped
                _end_uid(uid)
                _, status = os.waitpid(fork, 0)
            _end_uid(uid)   # what it started (or forked while it was ended), and its files
            _send(control, {"type": "ended", "status": status})
            fork = uid = status = None
        else:
            for fd in fds:
                os.close(fd)
            raise SystemExit(f"zygote: unexpected command {kind!r}")


if __name__ == "__main__":
    # The imports' objects move to the collector's permanent generation: a fork's first
    # collection no longer walks them, which wrote to (and so copied) every one of their
    # pages, in every child and clean-up helper (0.1 CPU s a submission).
    gc.freeze()
    serve(socket.socket(fileno=int(sys.argv[1])))
