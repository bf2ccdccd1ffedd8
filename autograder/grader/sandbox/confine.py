"""Confine this process: drop to the sandbox's uid, then install a seccomp filter.

Run inside bubblewrap as ``python -m grader_child.confine UID GID FILTER -- COMMAND...``
(UID -1: keep the uid; FILTER: the classic-BPF program in hex, or "-" for
none): it confines itself and then execs COMMAND (the grading child), so no
code of the submission ever runs with more. Without bubblewrap the grader
calls ``confine`` in the child between fork and exec instead.

The filter is built grader-side (``autograder.grader.runner.seccomp_filter``); this
module only loads it. Standard library only: it runs before numpy or the
submission are imported.
"""
import ctypes
import os
import sys

PR_SET_NO_NEW_PRIVS = 38
PR_SET_SECCOMP = 22
SECCOMP_MODE_FILTER = 2


class _SockFprog(ctypes.Structure):
    """struct sock_fprog: the number of 8-byte instructions and a pointer to them."""
    _fields_ = [("len", ctypes.c_ushort), ("filter", ctypes.c_void_p)]


def confine(uid: int, gid: int, program: bytes):
    """Become ``uid``/``gid`` with no supplementary groups (when ``uid >= 0``),
    set no-new-privileges and load the seccomp ``program`` (when not empty).

    Raises OSError if any step fails: a child that cannot be confined must not run.
    """
    if uid >= 0:
        os.setgroups([])
        os.setresgid(gid, gid, gid)
        os.setresuid(uid, uid, uid)   # from root: all capabilities go too
    libc = ctypes.CDLL(None, use_errno=True)
    arg = ctypes.c_ulong
    if libc.prctl(arg(PR_SET_NO_NEW_PRIVS), arg(1), arg(0), arg(0), arg(0)) != 0:
        raise OSError(ctypes.get_errno(), "prctl(PR_SET_NO_NEW_PRIVS) failed")
    if program:
        buffer = ctypes.create_string_buffer(program, len(program))
        fprog = _SockFprog(len(program) // 8, ctypes.addressof(buffer))
        if libc.prctl(arg(PR_SET_SECCOMP), arg(SECCOMP_MODE_FILTER),
                      arg(ctypes.addressof(fprog)), arg(0), arg(0)) != 0:
            raise OSError(ctypes.get_errno(), "prctl(PR_SET_SECCOMP) failed")


def main(argv):
    uid, gid, program = int(argv[0]), int(argv[1]), argv[2]
    if argv[3] != "--":
        raise SystemExit("usage: confine UID GID FILTER -- COMMAND...")
    confine(uid, gid, b"" if program == "-" else bytes.fromhex(program))
    try:
        os.execv(argv[4], argv[4:])
    except OSError as error:   # one line the grader can read back from stderr
        raise SystemExit(f"confine: as uid {os.getuid()}: {argv[4]}: {error.strerror}")


if __name__ == "__main__":
    main(sys.argv[1:])
