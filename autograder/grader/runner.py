"""Run one function of an untrusted submission in a sandboxed child process.

The child (``autograder/grader/sandbox/child.py``) sees only the Python
installation, numpy, ``kinlib``, its own two modules and the submission.
Where Debian's ``bubblewrap`` is installed the child runs in it: no network,
no capabilities, a read-only system (and /proc), its own small /tmp, its own
process tree, an empty environment, and none of the reference, golden
files, other submissions or grader state in view. Where bubblewrap does not
work, nothing is graded (``sandbox_mode`` raises SandboxUnavailable with the
reason, ``sandbox_check``) unless the TA asked for the resource limits alone
(KIN_SANDBOX=limits-only, the CLI's --unsandboxed); ``sandbox_description()``
then says so.

Limits, in every mode: a CPU budget per case (``autograder.grader.budgets``; the
child's processes as /proc shows them to the grader, plus the grader's own
work for the case; RLIMIT_CPU behind it), address space, size of files
written, open files; the memory of all the child's processes together where
the grader can make a cgroup (``sandbox/memory_cgroup.py``; elsewhere the
seccomp filter refuses memfd_create); printed output is cut to a few KB per
case. The wall
clock is only a hang guard (``Limits.wall_guard``): a case it stops with CPU
budget left failed only if it sat idle (sleep, input); otherwise the machine
was busy, and the case runs again, and is marked ``busy`` (not graded, never
a zero) if it still cannot finish. A case that runs out of budget, hangs or
crashes the child costs that case; the child is started again for the cases
after it. Under a root grader the children of one submission are forked in
one sandbox (``sandbox/forks.py``; ``run_function``'s ``sandbox``), each
with a uid of its own.

Nothing the child sends is trusted (tests/test_grader_hostile.py): a
message may be forged, huge, nested a million deep, or never finished; the
child may stop reading, or make the grader's references compute for hours.
The grader's waits, writes and its own work for a case all end at the
case's deadline, and the texts it keeps from the child are cut to size.
The child's self-reports (its inputs changed, its result shares memory)
are as trustworthy as the submission, which runs in the same process.

Defence in depth, in every mode where it can apply (sandbox_description()
says which did): when the grader is root, the child is not (a uid of its
own, so RLIMIT_NPROC bounds its processes; in limits-only mode only where
other users can read the Python installation), and a seccomp filter
(``seccomp_filter``, x86_64 and aarch64) refuses new namespaces, mounts,
ptrace, bpf, keyrings, io_uring and modules, SysV shared memory, memfds
where no memory cgroup counts them, and, without bubblewrap, signals to the
grader.
"""
from __future__ import annotations

import contextlib
import dataclasses
import functools
import json
import math
import os
import platform
import resource
import secrets
import select
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from . import sandbox_check
from .sandbox import memory_cgroup
from .sandbox.confine import confine
from .sandbox.limit_checks import LimitChecks
from .sandbox_check import LIMITS_ONLY_NOTICE, SandboxUnavailable  # noqa: F401 - callers catch it here
from .sandbox.bounded_json import MessageRefused, check_size, decode_answer, parse_message
from .sandbox.fast_encode import encode   # kinlib.serialize.encode, faster for arrays and Bones
from .sandbox.protocol import decode

PACKAGE = Path(__file__).resolve().parent
KINLIB = PACKAGE.parents[1] / "kinlib"
CHILD_PACKAGE = PACKAGE / "sandbox"
# Texts from the child are cut grader-side too: the child's own caps are
# code the submission can patch (its output, error messages, tracebacks).
OUTPUT_CHARACTERS = 5000
MESSAGE_CHARACTERS = 1000
MARKER_VARIABLE = "KIN_GRADER_CHILD"   # limits-only: finds the child's descendants (see _kill_marked)
WALL_FACTOR = 10          # a case's wall guard is this many times its CPU budget ...
MIN_WALL_GUARD = 30.0     # ... and at least this many seconds
POLL_SECONDS = 0.05       # how often the grader reads the child's CPU time while it waits
IDLE_SHARE = 0.5          # a wall guard hit with more than this share of idle time is a hang, not load
BUSY = "not graded: the grading machine was too busy — regrade"


@dataclass(frozen=True)
class Limits:
    """What a submission may use. A case's real limit is its CPU budget
    (``autograder.grader.budgets``: a multiple of the reference's CPU time on this
    machine, measured at grading time); the wall-clock limits only catch hangs
    and are several times larger, so a busy machine does not cost points."""
    case_seconds: float | None = None   # wall guard of one case; None: WALL_FACTOR x its budget, >= 30 s
    case_cpu_seconds: float = 10.0    # CPU budget of a case that has none of its own (see budgets.py)
    function_seconds: float = 20.0    # after a case failed on time, no new child once the function's
                                      # cases were charged this much (CPU, plus time spent hanging idle)
    load_seconds: float = 120.0       # wall guard to start and import the submission
    load_cpu_seconds: float = 20.0    # CPU time to start and import the submission
    cpu_seconds: int = 120            # RLIMIT_CPU of one child (raised to cover the budgets of its cases)
    memory_bytes: int = 2 * 2**30     # address space of the child
    file_bytes: int = 16 * 2**20      # largest file the child may write
    processes: int = 64               # RLIMIT_NPROC of the child's own uid (see sandbox_uid)
    open_files: int = 64              # RLIMIT_NOFILE: bounds memfds and pipes x file_bytes
    tmp_bytes: int = 64 * 2**20       # size of the sandbox's /tmp (bubblewrap; tmpfs is RAM)

    @property
    def submission_memory_bytes(self) -> int:
        """The memory limit of all of a child's processes together (its cgroup's
        memory.max, ``sandbox/memory_cgroup.py``): 2144 MB by default.

        The argument: an honest submission runs in the one child process, whose
        memory fits in its address space (``memory_bytes``), and may fill its /tmp
        (``tmp_bytes``, a tmpfs: RAM charged to the cgroup); 32 MB more cover
        bubblewrap's own two processes, page tables and pipe buffers. So nothing
        that grades under the per-process limits meets this one, while forking,
        memfds, shared memory and tmpfs files cannot add up past it.
        """
        return self.memory_bytes + self.tmp_bytes + 32 * 2**20

    def wall_guard(self, budget: float) -> float:
        """Wall seconds after which a case with ``budget`` CPU seconds is stopped as a hang."""
        if self.case_seconds is not None:
            return self.case_seconds
        return max(MIN_WALL_GUARD, WALL_FACTOR * budget)


def bubblewrap() -> str | None:
    """Path of bwrap if it is installed and works here, else None (``sandbox_check.probe``)."""
    found = sandbox_check.probe()
    return found.path if found.works else None


@functools.lru_cache(maxsize=None)
def bwrap_sizes_tmpfs(path: str) -> bool:
    """Does this bwrap have --size (bubblewrap >= 0.7)? Without it the
    sandbox's /tmp and /dev/shm are unbounded (tmpfs: the host's RAM)."""
    probe = subprocess.run([path, "--ro-bind", "/", "/", "--size", "1048576", "--tmpfs", "/tmp", "true"],
                           capture_output=True, timeout=20)
    return probe.returncode == 0


@functools.lru_cache(maxsize=None)
def _bwrap_accepts(path: str, *options: str) -> bool:
    """Does this bwrap run ``true`` with ``options`` (e.g. --disable-userns, bubblewrap >= 0.8)?"""
    probe = subprocess.run([path, "--ro-bind", "/", "/", *options, "true"],
                           capture_output=True, timeout=20)
    return probe.returncode == 0


# ---- defence in depth: a uid of its own and a seccomp filter ---------------------------
#
# The child never runs as root: when the grader is root, each child gets a
# uid of its own, SANDBOX_UID_BASE + a number unique among the live
# children, with no passwd entry, no groups and no files. So it cannot write
# anything only root may write (/proc/sys, the grader's files), cannot signal
# the grader or another child, and RLIMIT_NPROC, which Linux does not enforce
# for root, bounds its processes and threads (a fork bomb): that is the pids
# limit (and pids.max of the child's cgroup, where the grader can make one:
# sandbox/memory_cgroup.py, whose memory limit counts all its processes together).
# When the grader is not root, the child keeps the grader's uid (and
# RLIMIT_NPROC counts all of that user's processes).
SANDBOX_UID_BASE = 2**30

# Syscall numbers of the seccomp filter, per architecture, with the audit value
# the kernel puts in seccomp_data.arch (AUDIT_ARCH_X86_64 = EM_X86_64 (62) |
# 64-bit | little-endian; AUDIT_ARCH_AARCH64 = EM_AARCH64 (183) | the same).
# Numbers from the kernel's asm/unistd_64.h (x86_64) and asm-generic/unistd.h
# (aarch64). On any other architecture there is no filter, and
# sandbox_description() says so.
_DENIED = ("ptrace", "process_vm_readv", "process_vm_writev", "kcmp", "pidfd_getfd",
           "pidfd_open", "pidfd_send_signal", "unshare", "setns", "mount", "umount2",
           "pivot_root", "chroot", "open_tree", "move_mount", "fsopen", "fsconfig", "fsmount",
           "fspick", "mount_setattr", "open_by_handle_at", "name_to_handle_at", "bpf",
           "perf_event_open", "userfaultfd", "keyctl", "add_key", "request_key",
           "io_uring_setup", "io_uring_enter", "io_uring_register", "kexec_load",
           "kexec_file_load", "init_module", "finit_module", "delete_module", "swapon",
           "swapoff", "reboot", "acct", "quotactl", "lookup_dcookie", "fanotify_init",
           "iopl", "ioperm")
_SIGNALS = ("kill", "tkill", "tgkill", "rt_sigqueueinfo", "rt_tgsigqueueinfo")
SECCOMP_ARCHES = {
    "x86_64": (0xC000003E, dict(
        ptrace=101, process_vm_readv=310, process_vm_writev=311, kcmp=312, pidfd_getfd=438,
        pidfd_open=434, pidfd_send_signal=424, unshare=272, setns=308, mount=165, umount2=166,
        pivot_root=155, chroot=161, open_tree=428, move_mount=429, fsopen=430, fsconfig=431,
        fsmount=432, fspick=433, mount_setattr=442, open_by_handle_at=304,
        name_to_handle_at=303, bpf=321, perf_event_open=298, userfaultfd=323, keyctl=250,
        add_key=248, request_key=249, io_uring_setup=425, io_uring_enter=426,
        io_uring_register=427, kexec_load=246, kexec_file_load=320, init_module=175,
        finit_module=313, delete_module=176, swapon=167, swapoff=168, reboot=169, acct=163,
        quotactl=179, lookup_dcookie=212, fanotify_init=300, iopl=172, ioperm=173,
        clone=56, clone3=435, kill=62, tkill=200, tgkill=234, rt_sigqueueinfo=129,
        rt_tgsigqueueinfo=297, memfd_create=319, memfd_secret=447, shmget=29,
        msgget=68, semget=64, mq_open=240)),
    "aarch64": (0xC00000B7, dict(
        ptrace=117, process_vm_readv=270, process_vm_writev=271, kcmp=272, pidfd_getfd=438,
        pidfd_open=434, pidfd_send_signal=424, unshare=97, setns=268, mount=40, umount2=39,
        pivot_root=41, chroot=51, open_tree=428, move_mount=429, fsopen=430, fsconfig=431,
        fsmount=432, fspick=433, mount_setattr=442, open_by_handle_at=265,
        name_to_handle_at=264, bpf=280, perf_event_open=241, userfaultfd=282, keyctl=219,
        add_key=217, request_key=218, io_uring_setup=425, io_uring_enter=426,
        io_uring_register=427, kexec_load=104, kexec_file_load=294, init_module=105,
        finit_module=273, delete_module=106, swapon=224, swapoff=225, reboot=142, acct=89,
        quotactl=60, lookup_dcookie=18, fanotify_init=262,   # no iopl/ioperm on arm64
        clone=220, clone3=435, kill=129, tkill=130, tgkill=131, rt_sigqueueinfo=138,
        rt_tgsigqueueinfo=240, memfd_create=279, memfd_secret=447, shmget=194,
        msgget=186, semget=190, mq_open=180)),
}
# clone() flags that make namespaces (CLONE_NEWNS, NEWCGROUP, NEWUTS, NEWIPC,
# NEWUSER, NEWPID, NEWNET); clone's first argument is the flags on both arches.
# Memory outside the address-space limit (see sandbox/memory_cgroup.py): refused
# with ENOSYS, as by a kernel without them, so that a library falls back.
_CLONE_NAMESPACES = 0x7E020000
_NO_CGROUP_MEMORY = ("memfd_create", "memfd_secret")   # refused unless a memory cgroup counts them
_ALWAYS_NO_MEMORY = ("shmget",)   # SysV segments outlive their processes; nothing graded needs them
# nor SysV message queues and semaphores or POSIX message queues, which would also carry
# state from one function's child to the next in a submission's sandbox (sandbox/forks.py)
_OUTLIVES_PROCESSES = ("msgget", "semget", "mq_open")
_X32_SYSCALL_BIT = 0x40000000


def seccomp_filter(protected_pids=(), machine: str | None = None,
                   memory_cgroup: bool = False) -> bytes | None:
    """The seccomp filter of the grading child, as a classic-BPF program.

    It fails with EPERM: the syscalls of ``_DENIED`` (namespaces, mounts,
    ptrace and reading other processes' memory, bpf, keyrings, io_uring
    (its requests pass no filter), modules, ...); clone() with a namespace
    flag; kill and the other signal senders aimed at ``protected_pids``
    (their first argument, as a 32-bit pid: give the grader's pid, -pgid
    and -1). clone3 fails with ENOSYS, so that the C library falls back to
    clone (whose flags the filter can see; clone3's are behind a pointer).
    shmget, msgget, semget and mq_open fail with ENOSYS, and so do memfd_create and memfd_secret
    unless ``memory_cgroup`` (the child is in a memory cgroup, which counts
    their pages): memory outside the address-space limit.
    Any other architecture than the one the filter is for (a 32-bit or x32
    syscall) kills the process.

    Returns None for an architecture without syscall numbers here
    (``machine`` defaults to this one's).
    """
    known = SECCOMP_ARCHES.get(machine or platform.machine())
    if known is None:
        return None
    audit_arch, number = known
    LD, JEQ, JGE, JSET, RET = 0x20, 0x15, 0x35, 0x45, 0x06   # BPF_LD|W|ABS, BPF_JMP|..|K, BPF_RET|K
    NR, ARCH, ARG0 = 0, 4, 16          # offsets in struct seccomp_data (arg 0: its low 32 bits)
    KILL, ALLOW = 0x80000000, 0x7FFF0000
    EPERM, ENOSYS = 0x00050000 | 1, 0x00050000 | 38   # SECCOMP_RET_ERRNO | errno
    code = [(LD, 0, 0, ARCH), (JEQ, 1, 0, audit_arch), (RET, 0, 0, KILL), (LD, 0, 0, NR)]
    if audit_arch == SECCOMP_ARCHES["x86_64"][0]:
        code += [(JGE, 0, 1, _X32_SYSCALL_BIT), (RET, 0, 0, EPERM)]
    for name in _DENIED:
        if name in number:
            code += [(JEQ, 0, 1, number[name]), (RET, 0, 0, EPERM)]
    code += [(JEQ, 0, 1, number["clone3"]), (RET, 0, 0, ENOSYS)]
    for name in _ALWAYS_NO_MEMORY + _OUTLIVES_PROCESSES + (() if memory_cgroup else _NO_CGROUP_MEMORY):
        code += [(JEQ, 0, 1, number[name]), (RET, 0, 0, ENOSYS)]
    code += [(JEQ, 0, 4, number["clone"]), (LD, 0, 0, ARG0),
             (JSET, 0, 1, _CLONE_NAMESPACES), (RET, 0, 0, EPERM), (LD, 0, 0, NR)]
    targets = sorted({pid & 0xFFFFFFFF for pid in protected_pids})
    if targets:
        for name in _SIGNALS:
            code += [(JEQ, 0, 2 + 2 * len(targets), number[name]), (LD, 0, 0, ARG0)]
            for target in targets:
                code += [(JEQ, 0, 1, target), (RET, 0, 0, EPERM)]
            code += [(LD, 0, 0, NR)]
    code += [(RET, 0, 0, ALLOW)]
    return b"".join(struct.pack("=HBBI", *instruction) for instruction in code)


def grader_pids() -> list[int]:
    """The kill() targets that would reach the grader: its pid and its
    parents' (a batch's pool worker and the CLI above it), their process
    groups, and -1 (everyone)."""
    pids, pid = [], os.getpid()
    while pid > 0 and len(pids) < 16:
        pids.append(pid)
        try:
            with open(f"/proc/{pid}/stat", "rb") as file:   # "pid (comm) state ppid ..."
                pid = int(file.read().rsplit(b")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            break
    groups = set()
    for pid in pids:
        try:
            groups.add(os.getpgid(pid))
        except OSError:
            pass
    return pids + [-group for group in sorted(groups) if group > 0] + [-1]


# The probe loads the filter in a fresh Python, then asks for unshare(0) (a no-op
# that the filter refuses with EPERM) through the C library, on every Python
# version: os.unshare exists only from 3.12, and there a refused call raises.
_SECCOMP_PROBE = """
import ctypes, errno, sys
sys.path.insert(0, sys.argv[1])
from confine import confine
confine(-1, -1, bytes.fromhex(sys.argv[2]))
libc = ctypes.CDLL(None, use_errno=True)
if libc.unshare(0) == 0 or ctypes.get_errno() != errno.EPERM:
    sys.exit("the filter loaded but did not refuse unshare")
"""


@functools.lru_cache(maxsize=None)
def seccomp_works() -> bool:
    """Does this kernel load the filter, and does it then refuse what it should
    (seccomp may be off in a container)?"""
    program = seccomp_filter()
    if program is None:
        return False
    probe = subprocess.run([sys.executable, "-s", "-c", _SECCOMP_PROBE, str(CHILD_PACKAGE), program.hex()],
                           capture_output=True, timeout=20)
    return probe.returncode == 0


def sandbox_uid() -> int | None:
    """The base of the children's uids when the grader is root, else None (see SANDBOX_UID_BASE).

    Limits-only mode needs the Python installation, numpy and kinlib
    readable by other users on the host (bubblewrap binds them, so there
    it does not): a Python under /root (pyenv's default) is not, and then
    the child stays root there (the seccomp filter still keeps it from
    signalling the grader), and sandbox_description() says so.
    """
    if os.geteuid() != 0:
        return None
    if sandbox_mode() == "limits-only" and not _usable_by_others():
        return None
    return SANDBOX_UID_BASE


@functools.lru_cache(maxsize=None)
def _usable_by_others() -> bool:
    """Can a uid with no groups run this Python with numpy, kinlib and the child package?"""
    import numpy

    needed = [Path(sys.executable), Path(os.__file__), Path(numpy.__file__),
              KINLIB / "__init__.py", CHILD_PACKAGE / "child.py"]
    for path in needed:
        path = path.resolve()
        if not path.stat().st_mode & 0o004:
            return False
        if any(not folder.stat().st_mode & 0o001 for folder in path.parents):
            return False
    return True


_BWRAP = "unknown"   # bwrap's path once probed, None if it does not work here
_PROBE = None        # the sandbox_check.Probe behind _BWRAP


def bubblewrap_works() -> bool:
    """Does bubblewrap work here (probed once per process)?"""
    global _BWRAP, _PROBE
    if _BWRAP == "unknown":
        _PROBE = sandbox_check.probe()
        _BWRAP = _PROBE.path if _PROBE.works else None
    return _BWRAP is not None


def sandbox_mode() -> str:
    """'limits-only' where the TA asked for it (KIN_SANDBOX=limits-only, the CLI's
    --unsandboxed), else 'bubblewrap'.

    Raises SandboxUnavailable (its message: why, and what to do) when
    bubblewrap does not work here and limits-only was not asked for.
    """
    if sandbox_check.limits_only_requested():
        return "limits-only"
    if not bubblewrap_works():
        raise SandboxUnavailable(sandbox_check.explain(_PROBE))
    return "bubblewrap"


def memory_description(limits: Limits = Limits()) -> str:
    """How all of a submission's processes together are kept to a memory limit here
    (``sandbox/memory_cgroup.py``: "memory: cgroup memory.max=... for the submission",
    or the fallback: "memory: per-process limit, memfd_create refused")."""
    uncounted = ("files in the host's tmpfs" if sandbox_mode() == "limits-only" else
                 None if bwrap_sizes_tmpfs(_BWRAP) else "/tmp, unbounded in bubblewrap < 0.7")
    return memory_cgroup.description(limits.submission_memory_bytes, seccomp_works(), uncounted)


def sandbox_description() -> str:
    """What confines a submission here, in one sentence for the grade report."""
    memory = memory_description()
    uid = sandbox_uid()
    if seccomp_works():
        seccomp = ("a seccomp filter (no new namespaces, mounts, ptrace, bpf, keyrings, "
                   "io_uring or kernel modules)")
    elif platform.machine() in SECCOMP_ARCHES:
        seccomp = "no seccomp filter (this kernel refused it)"
    else:
        seccomp = f"no seccomp filter (unknown architecture {platform.machine()})"
    if sandbox_mode() == "bubblewrap":
        if uid is not None and _bwrap_accepts(_BWRAP, "--perms", "1777", "--tmpfs", "/tmp"):
            who = "as a uid of their own (not root) with a process limit"
        elif _bwrap_accepts(_BWRAP, "--unshare-user", "--disable-userns"):
            who = "as this user in a user namespace that cannot make more"
        else:
            who = "as this user" + (" (root: bubblewrap is older than 0.5)" if uid is not None else "")
        return ("submissions run in bubblewrap: no network, read-only system, "
                f"no view of the reference or other files, {who}, {seccomp}, "
                f"plus resource limits; {memory}")
    if uid is None and os.geteuid() == 0:
        return (f"{LIMITS_ONLY_NOTICE}: submissions run with resource limits only, as root "
                "(this Python is not readable by other users, so they cannot run as a uid of "
                f"their own) with {seccomp}: they could read and write any file, signal "
                "other processes and use the network; " +
                ("the filter keeps signals from the grader and its parents" if seccomp_works()
                 else "they could signal the grader") + f"; {memory}")
    if uid is not None:
        return (f"{LIMITS_ONLY_NOTICE}: submissions run with resource limits only, as a "
                f"uid of their own (not root; as root where the grader's temporary folder "
                f"is closed to other users) with {seccomp}: they cannot write the grader's "
                "files or signal it, but could read any file every user may read and use "
                f"the network; {memory}")
    return (f"{LIMITS_ONLY_NOTICE}: submissions run with resource limits only, as this "
            f"user with {seccomp}: they could read and write files this user can and signal "
            "this user's other processes (" + ("the filter keeps signals from the grader "
                                               "itself" if seccomp_works() else
                                               "the grader included") +
            f"), and use the network; {memory}")


def _open_to_sandbox_uid(staging: Path, submission: Path) -> bool:
    """Limits-only mode as root: let the child's uid reach the staging folder
    and the submission, the grader's own temporary copies: the submission's
    folder gets search (o+x, not listing), the submission read (o+r), the
    staging folder both (o+rx: Python lists a folder on sys.path to import
    from it; it holds only the two links). True if the child can then reach
    them, i.e. every folder above them lets other users through too (a
    pytest tmp_path does not: then the child stays root)."""
    for path, bits in ((staging, 0o005), (submission.parent, 0o001), (submission, 0o004)):
        os.chmod(path, path.stat().st_mode | bits)
    return all(folder.stat().st_mode & 0o001
               for path in (staging.resolve(), submission.resolve()) for folder in path.parents)


def _child_environment(python_path: str) -> dict:
    env = {"PATH": "/usr/bin:/bin", "HOME": "/tmp", "PYTHONPATH": python_path,
           "PYTHONDONTWRITEBYTECODE": "1", "PYTHONHASHSEED": "0", "MPLBACKEND": "Agg",
           "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
           "LANG": "C.UTF-8"}
    for name in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE"):  # needed on some CPUs
        if name in os.environ:
            env[name] = os.environ[name]
    return env


def _bwrap_command(submission: Path, fds, limits: Limits, memory_cgroup: bool = False,
                   zygote: bool = False) -> list[str]:
    """The bwrap command line of a child (``memory_cgroup``: it will run in a memory
    cgroup, so the seccomp filter may let memfd_create through; ``zygote``: the
    submission's zygote, ``sandbox/forks.py``, which keeps the sandbox's root uid
    and gives each child it forks a uid of its own)."""
    # --cap-drop ALL: started by root, bwrap would otherwise leave the child
    # every capability in its namespaces, and with CAP_SYS_ADMIN the child can
    # remount the read-only binds writable (mount(MS_REMOUNT | MS_BIND)) and
    # write the grader's own files (autograder/grader/sandbox, kinlib) on the host.
    # --remount-ro /proc: the child may be uid 0 of the host (a grader run as
    # root with a bwrap older than 0.5, see below), and the kernel
    # lets uid 0 write /proc/sys by file mode alone, capabilities or not
    # (kernel.core_pattern = "|program" runs a program as root on the host);
    # bwrap covers /proc/sys only if access(W_OK) on the folder succeeds, and
    # the folder is mode 0555, so it may not. A read-only /proc also keeps the
    # child from writing a uid_map for a nested user namespace.
    # --size, and --remount-ro for / and /dev: every tmpfs is RAM of the host;
    # the child may write only /tmp and /dev/shm, each up to a size.
    def size(limit):   # for the next --tmpfs
        return ["--size", str(limit)] if bwrap_sizes_tmpfs(_BWRAP) else []

    # The child's own uid (see SANDBOX_UID_BASE): bwrap itself stays root to
    # set up the mounts; grader_child.confine, first in the sandbox, switches
    # to the uid (for that alone it keeps CAP_SETUID and CAP_SETGID, which go
    # with the switch) and loads the seccomp filter before it execs the child.
    # The uid is random: the child's pid is not known yet, and bubblewrap's
    # pid namespace hides it. Without root, bwrap makes a user namespace; with
    # --disable-userns the child cannot make another one.
    # As root, no user namespace (--unshare-all would make one mapping uid 0
    # to the host's 0, where the switch is impossible): the other namespaces
    # one by one, and new ones are the seccomp filter's to refuse.
    # The child's uid owns no folder: /tmp and /dev/shm must be open to all
    # (sticky), and so must the mount points bwrap makes (bubblewrap >= 0.5).
    perms = (["--perms", "1777"] if _bwrap_accepts(_BWRAP, "--perms", "1777", "--tmpfs", "/tmp")
             else [])
    uid, caps, unshare = sandbox_uid() if perms else None, [], ["--unshare-all"]
    if uid is not None:
        uid += secrets.randbelow(2**29)
        caps = ["--cap-add", "CAP_SETUID", "--cap-add", "CAP_SETGID"]
        unshare = ["--unshare-ipc", "--unshare-pid", "--unshare-net", "--unshare-uts",
                   "--unshare-cgroup-try"]
    else:
        uid = -1
        if _bwrap_accepts(_BWRAP, "--unshare-user", "--disable-userns"):
            unshare += ["--unshare-user", "--disable-userns"]
    # no pid to protect: own pid namespace
    program = seccomp_filter(memory_cgroup=memory_cgroup) if seccomp_works() else None

    command = [_BWRAP, *unshare, "--die-with-parent", "--clearenv",
               "--cap-drop", "ALL", *caps,
               "--ro-bind", "/usr", "/usr", "--proc", "/proc", "--remount-ro", "/proc",
               "--dev", "/dev", *perms, *size(2**20), "--tmpfs", "/dev/shm", "--remount-ro", "/dev",
               *perms, *size(limits.tmp_bytes), "--tmpfs", "/tmp", "--chdir", "/tmp"]
    for name in ("lib", "lib64", "bin", "sbin"):
        top = Path("/") / name
        if top.is_symlink():
            command += ["--symlink", os.readlink(top), str(top)]
        elif top.is_dir():
            command += ["--ro-bind", str(top), str(top)]
    first_bind = len(command)
    for prefix in sorted({sys.base_prefix, sys.prefix}):
        command += ["--ro-bind", prefix, prefix]
    command += ["--ro-bind", str(KINLIB), "/sandbox/lib/kinlib",
                "--ro-bind", str(CHILD_PACKAGE), "/sandbox/lib/grader_child",
                "--ro-bind", str(submission), "/sandbox/submission.json"]
    for key, value in _child_environment("/sandbox/lib").items():
        command += ["--setenv", key, value]
    if perms:   # bwrap makes missing mount points mode 0700: closed to the child's uid
        targets = [command[i + 2] for i in range(first_bind, len(command) - 2)
                   if command[i] == "--ro-bind"]
        command[first_bind:first_bind] = [option for folder in _mount_point_folders(targets)
                                          for option in ("--perms", "0755", "--dir", folder)]
    command += ["--remount-ro", "/"]   # last: the binds above need their mount points made first
    # abspath: "venv/../venv/bin/python" (a relative or dotted path the grader was started
    # by) names folders the sandbox does not have; the venv's own path must stay (not realpath)
    python = os.path.abspath(sys.executable)
    uid = -1 if zygote else uid
    confined = [python, "-s", "-m", "grader_child.confine", str(uid), str(uid),
                program.hex() if program else "-", "--"]
    module = "grader_child.zygote" if zygote else "grader_child.child"
    return command + confined + [python, "-s", "-m", module, *map(str, fds)]


def _mount_point_folders(targets) -> list[str]:
    """The folders bwrap would make for bind ``targets`` (e.g. /root and /root/.pyenv
    for /root/.pyenv/versions/3.11, or /tmp/x for a venv in /tmp/x/.venv): ancestors
    not in /usr, /dev or /proc, not /tmp itself and not themselves bound."""
    folders = []
    for target in targets:
        for folder in reversed(Path(target).parents):
            if str(folder) in ("/", "/tmp") or str(folder) in folders or folder.parts[1] in ("usr", "dev", "proc"):
                continue   # /tmp itself is the sandbox's own tmpfs (1777); folders below it are made
            if any(folder == Path(t) or Path(t) in folder.parents for t in targets):
                continue
            folders.append(str(folder))
    return folders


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


class CaseTimeout(Exception):
    pass


class CpuExhausted(CaseTimeout):
    """The case (the child's processes and the grader's work for it) used up its CPU budget."""


CLOCK_TICKS = os.sysconf("SC_CLK_TCK")


def _stat_fields(pid: int) -> list[str] | None:
    """/proc/<pid>/stat after the command name (field 3, the state, first); None if gone."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as file:
            text = file.read().decode(errors="replace")
    except OSError:
        return None
    return text[text.rindex(")") + 2:].split()


def _schedstat_ns(pid: int) -> int:
    """Nanoseconds the threads of ``pid`` ran or waited to run (/proc/<pid>/task/*/schedstat)."""
    total = 0
    try:
        tasks = os.listdir(f"/proc/{pid}/task")
    except OSError:
        return 0
    for task in tasks:
        try:
            with open(f"/proc/{pid}/task/{task}/schedstat") as file:
                running, waiting = file.read().split()[:2]
            total += int(running) + int(waiting)
        except (OSError, ValueError):
            pass
    return total


class ProcessTreeClock:
    """CPU seconds used by a child and all its descendants, read by the grader from /proc.

    The child's own reports are not used: the submission runs in the child
    and could forge them. /proc/<pid>/stat gives user + system time of each
    process (all its threads) and of its children that exited and were
    reaped; the tree is found again every second (processes forked later).
    """

    RESCAN_SECONDS = 1.0

    def __init__(self, root: int):
        self.root = root
        self.pids = {root}
        self._scanned = -self.RESCAN_SECONDS
        self._last = 0.0

    def _rescan(self):
        parents = {}
        for entry in os.listdir("/proc"):
            if entry.isdigit():
                fields = _stat_fields(int(entry))
                if fields is not None:
                    parents.setdefault(int(fields[1]), []).append(int(entry))
        tree, todo = set(), [self.root]
        while todo:
            pid = todo.pop()
            if pid not in tree:
                tree.add(pid)
                todo += parents.get(pid, [])
        self.pids = tree
        self._scanned = time.monotonic()

    def cpu_seconds(self) -> float:
        if time.monotonic() - self._scanned >= self.RESCAN_SECONDS:
            self._rescan()
        ticks = 0
        for pid in self.pids:
            fields = _stat_fields(pid)
            if fields is not None:   # utime, stime, cutime, cstime
                ticks += sum(int(value) for value in fields[11:15])
        # Never backwards: a process that exited before its parent reaped it drops out a moment.
        self._last = max(self._last, ticks / CLOCK_TICKS)
        return self._last

    def active_seconds(self) -> float:
        """Seconds the tree's threads ran or waited for a CPU (not sleeping)."""
        return sum(_schedstat_ns(pid) for pid in self.pids) / 1e9


def _grader_active_seconds() -> float:
    try:
        with open("/proc/thread-self/schedstat") as file:
            running, waiting = file.read().split()[:2]
        return (int(running) + int(waiting)) / 1e9
    except (OSError, ValueError):
        return 0.0


class CaseMeter:
    """The CPU time one case uses: the child's processes plus the grader's own work for it.

    ``check()`` raises CpuExhausted past the budget; the grader calls it while
    it waits for the child (every POLL_SECONDS) and when an answer arrives.
    """

    def __init__(self, clock: ProcessTreeClock, budget: float):
        self.clock, self.budget = clock, budget
        self._overhead = 0.0   # the grader's time spent reading /proc here
        self._child_start = clock.cpu_seconds()
        self._grader_start = time.thread_time()
        self._wall_start = time.monotonic()
        self._active_start = clock.active_seconds() + _grader_active_seconds()

    def child_seconds(self) -> float:
        return self.clock.cpu_seconds() - self._child_start

    def grader_seconds(self) -> float:
        return time.thread_time() - self._grader_start - self._overhead

    def cpu_seconds(self) -> float:
        entered = time.thread_time()
        try:
            return self.child_seconds() + self.grader_seconds()
        finally:
            self._overhead += time.thread_time() - entered

    def check(self):
        if self.cpu_seconds() > self.budget:
            raise CpuExhausted()

    def idle_seconds(self) -> float:
        """Wall time in which neither the child nor the grader ran or waited for a CPU:
        the submission slept or blocked (a load on the machine shows as waiting, not idle)."""
        active = self.clock.active_seconds() + _grader_active_seconds() - self._active_start
        return max(0.0, time.monotonic() - self._wall_start - active)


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
        try:
            os.killpg(self.process.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        try:
            self.process.kill()
        except ProcessLookupError:
            pass
        self.process.wait()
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


def _time_limit(deadline: float):
    """Raise CaseTimeout when ``deadline`` passes, even inside the grader's own work.

    The child can make the grader compute (a reference's Jacobian of a
    3000-bone chain runs for minutes, all grader-side); reads and writes on
    the pipes end at the deadline by themselves, this ends the computing.
    It needs SIGALRM, so it works in the main thread only, and only when no
    one else uses the timer; elsewhere the grader's own work is not timed.
    """
    return interval_timer(signal.ITIMER_REAL, signal.SIGALRM, deadline - time.monotonic(),
                           CaseTimeout)


def _cpu_limit(seconds: float):
    """Raise CpuExhausted when the grader itself has computed ``seconds`` of CPU
    (ITIMER_PROF), e.g. a reference the child called on a huge input. As
    _time_limit: main thread only, and only when no one else uses the timer."""
    return interval_timer(signal.ITIMER_PROF, signal.SIGPROF, seconds, CpuExhausted)


@contextlib.contextmanager
def interval_timer(timer: int, signum: int, seconds: float, stop: type[Exception]):
    """Raise ``stop()`` when ``timer`` (an ITIMER_*, delivering ``signum``) has run
    ``seconds`` (at least 1 ms); nothing where it cannot be used (see _time_limit).
    The one timer of the grader: the runner's limits and nbgrader's cells use it."""
    usable = (threading.current_thread() is threading.main_thread()
              and signal.getsignal(signum) == signal.SIG_DFL
              and signal.getitimer(timer) == (0.0, 0.0))
    if not usable:
        yield
        return

    def expire(signum, frame):
        raise stop()

    previous = signal.signal(signum, expire)
    try:
        signal.setitimer(timer, max(seconds, 0.001))
        yield
    finally:
        try:
            signal.setitimer(timer, 0)
        finally:
            signal.signal(signum, previous)


def _cut(text, limit: int) -> str:
    text = str(text)
    return text if len(text) <= limit else text[:limit] + f" [... {len(text) - limit} more characters]"


@dataclass
class CaseRun:
    """What came back from the child for one case: an answer, an error, or a failure to run.

    Attributes
    ----------
    case_id : str
        The case's id (``Case.id``).
    message : dict or None
        The child's ``"result"`` message as it arrived, undecoded (the
        sandbox's ``run_case`` builds it; ``cases.decode_reply`` turns it
        into a ``Reply`` for the case's check). None when there is no answer.
    error : str or None
        Why there is no answer: what the function raised, a limit that
        stopped it, or the child lost. None when ``message`` is there.
    output : str
        What the submission printed during the case (cut to ``OUTPUT_CHARACTERS``).
    seconds : float
        Wall time.
    cpu_seconds : float
        CPU time: the child's processes (from /proc) and the grader's work for it.
    budget : float
        The CPU budget it had, in seconds.
    out_of_budget : bool
        Stopped for using up its CPU budget: the only time-out that costs points.
    busy : bool
        Stopped by the wall guard with CPU budget left, twice: not graded (``BUSY``).
    idle_seconds : float
        Of the wall time, how long nothing ran or waited to run.
    """
    case_id: str
    message: dict | None = None
    error: str | None = None
    output: str = ""
    seconds: float = 0.0
    cpu_seconds: float = 0.0
    budget: float = 0.0
    out_of_budget: bool = False
    busy: bool = False
    idle_seconds: float = 0.0


@dataclass
class FunctionRun:
    """The cases of one function run from one submission (``run_function``).

    Attributes
    ----------
    function : str
        The function graded.
    runs : dict of str to CaseRun
        ``{case id: CaseRun}`` for the cases that were sent to a child;
        a case missing here did not run (see ``problem``).
    problem : str or None
        Why no case ran: the submission did not load, does not define the
        function, or loading was too slow. None when it loaded.
    load_failures : list of str
        Statements of the submission (other than the function's own) that
        raised while loading, as ``"where, line N: message"``.
    busy : bool
        ``problem`` is ``BUSY``: loading hit its wall guard with CPU left, twice.
    charged : float
        CPU seconds (and idle seconds of hangs) of the cases that failed on
        time, counted against ``Limits.function_seconds``.
    unfinished : (int, str) or None
        Loading ran out of its CPU budget, or hung idle, in this statement (its index
        in the statements file, from the child's ``loading`` messages), and how:
        ``"did not finish in 20 s of CPU"``. ``grade.Program`` leaves it out.
    """
    function: str
    runs: dict[str, CaseRun] = field(default_factory=dict)
    problem: str | None = None
    load_failures: list[str] = field(default_factory=list)
    busy: bool = False
    charged: float = 0.0
    unfinished: tuple[int, str] | None = None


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
        child.send({"type": "raise", "message": _cut(f"no such grader function {message.get('id')!r}",
                                                     MESSAGE_CHARACTERS)}, deadline)
        return
    try:
        value = function(*decode(message["args"], child_callable))
        child.send({"type": "return", "value": encode(value, callables.register)}, deadline)
    except (ChildGone, CaseTimeout):
        raise
    except Exception as error:  # noqa: BLE001 - the child's own arguments made it fail
        child.send({"type": "raise", "message": f"{type(error).__name__}: {error}"[:500]}, deadline)


def _call_child(child, key, args, callables, deadline):
    child.send({"type": "call", "id": key, "args": encode(list(args), callables.register)}, deadline)
    while True:
        message = child.receive(deadline)
        if message["type"] == "return":
            return decode(message.get("value"))
        if message["type"] == "raise":
            raise RuntimeError("a function of the submission raised "
                               + _cut(message.get("message"), MESSAGE_CHARACTERS))
        if message["type"] == "call":
            _serve_call(child, message, callables, deadline)
        else:
            raise ChildGone(f"sent {message['type']!r} while answering a call")


def run_function(submission: Path, function: str, cases: list[dict], references: dict,
                 callbacks_for, limits: Limits = Limits(), staging: Path | None = None,
                 budgets: dict | None = None, sandbox=None) -> FunctionRun:
    """Run ``cases`` of ``function`` from ``submission`` in sandboxed children.

    ``references`` maps the names of the other assignment functions to the
    reference versions the child may call; ``callbacks_for(case)`` gives the
    grader-side callables a case's arguments refer to (by id). ``budgets``
    maps case ids to CPU seconds (``autograder.grader.budgets``); a case without one
    gets ``limits.case_cpu_seconds``.

    A case that hits its wall guard with CPU budget left (the machine is
    busy, not the code slow) is run once more on its own at the end, with
    twice the wall guard; if that too runs out, ``CaseRun.busy`` says it was
    not graded. Loading likewise.

    ``sandbox`` (a ``sandbox.forks.SubmissionSandbox`` of ``submission``): the
    children are forked in it instead of each starting a sandbox of its own.
    """
    budgets = budgets or {}
    result = FunctionRun(function)
    own_staging = staging is None
    if own_staging:
        staging = Path(tempfile.mkdtemp(prefix="kin-grader-"))
        (staging / "kinlib").symlink_to(KINLIB)
        (staging / "grader_child").symlink_to(CHILD_PACKAGE)
    try:
        for attempt in (1, 2):   # loading that hit its wall guard with CPU left: once more
            result.problem, result.busy, result.runs, result.charged = None, False, {}, 0.0
            result.unfinished = None
            _run_cases(submission, function, list(cases), references, callbacks_for, limits,
                       budgets, staging, result, wall_scale=attempt, sandbox=sandbox)
            if not result.busy:
                break
        if not result.problem:
            for case in cases:   # again, one at a time, with twice the wall guard
                if result.runs.get(case["id"], CaseRun(case["id"])).busy:
                    _run_cases(submission, function, [case], references, callbacks_for, limits,
                               budgets, staging, result, wall_scale=2, rerun=True, sandbox=sandbox)
                    if result.problem:   # its loading was too slow this time
                        result.runs[case["id"]] = CaseRun(case["id"], error=BUSY, busy=True)
                        result.problem, result.busy = None, False
                        result.unfinished = None
    finally:
        if own_staging:
            shutil.rmtree(staging, ignore_errors=True)
    return result


def _run_cases(submission, function, cases, references, callbacks_for, limits, budgets,
               staging, result, wall_scale=1, rerun=False, sandbox=None):
    remaining = cases
    while remaining:
        if result.charged > limits.function_seconds and not rerun:   # a re-run is owed
            for case in remaining:  # a hanging function does not get a full budget per case
                result.runs[case["id"]] = CaseRun(
                    case["id"], error=f"not run: {function} used up {limits.function_seconds:g} s "
                    "of CPU (or of hanging) on earlier cases")
            break
        # RLIMIT_CPU, the kernel's own stop: past every budget this child may use
        need = limits.load_cpu_seconds + sum(budgets.get(c["id"], limits.case_cpu_seconds)
                                             for c in remaining)
        child_limits = dataclasses.replace(limits, cpu_seconds=max(limits.cpu_seconds,
                                                                   math.ceil(need) + 5))
        try:
            child = (sandbox.child(child_limits) if sandbox is not None
                     else Child(submission, child_limits, staging))
        except OSError as error:   # limits-only: this Python cannot be run as the child's uid
            result.problem = f"the grading child could not start: {error}"
            break
        try:
            remaining = _run_in_child(child, function, remaining, references, callbacks_for,
                                      limits, result, budgets, wall_scale)
        finally:
            child.kill()
        if result.problem:
            break


def _run_in_child(child, function, cases, references, callbacks_for, limits, result,
                  budgets=None, wall_scale=1):
    """Run cases until done or the child dies; return the cases not yet run."""
    budgets = budgets or {}
    message = _load_in_child(child, function, cases, references, limits, result, wall_scale)
    if message is None or not _loaded(message, function, result):
        return []
    for index, case in enumerate(cases):
        if not _run_case_in_child(child, case, references, callbacks_for, limits, result,
                                  budgets, wall_scale):
            return cases[index + 1:]
    return []


def _load_in_child(child, function, cases, references, limits, result, wall_scale):
    """Send the job, return the child's reply; None if loading hit a limit or lost the child.

    Before each statement the child says ``{"type": "loading", "statement": N}``
    (``statement`` None once all ran): when loading runs out of its CPU budget
    or hangs, ``result.unfinished`` names the statement that was running.
    """
    proxies = sorted(references)
    load_deadline = time.monotonic() + limits.load_seconds * wall_scale
    load = CaseMeter(child.clock, limits.load_cpu_seconds)
    child.watch = load.check
    running = None   # the statement the child last said it started
    try:
        child.send({"type": "job", "source": child.source, "function": function,
                    "proxies": proxies, "cases": [{k: v for k, v in c.items() if k != "grader"}
                                                  for c in cases]}, load_deadline)
        while (message := child.receive(load_deadline))["type"] == "loading":
            statement = message.get("statement")
            running = statement if type(statement) is int and statement >= 0 else None
        return message
    except CpuExhausted:
        result.problem = f"loading the submission used more than {limits.load_cpu_seconds:g} s of CPU time"
        if running is not None:
            result.unfinished = (running, f"did not finish in {limits.load_cpu_seconds:g} s of CPU")
        return None
    except CaseTimeout:
        if load.idle_seconds() > IDLE_SHARE * limits.load_seconds * wall_scale:
            result.problem = (f"loading the submission took longer than {limits.load_seconds * wall_scale:g} s"
                              " (it waited without computing: sleep or input?)")
            if running is not None:
                result.unfinished = (running, f"did not finish in {limits.load_seconds * wall_scale:g} s: "
                                              "it waited without computing (sleep or input?)")
        else:
            result.problem, result.busy = BUSY, True
        return None
    except ChildGone as gone:   # with the child's last words: a broken sandbox is not load
        tail = child.stderr_tail(1500).strip()
        cause = sandbox_check.cause_of(tail)
        result.problem = (f"loading the submission failed: {gone}" + (f"; cause: {cause}" if cause else "")
                          + (f"\n--- the child's stderr, last lines ---\n{tail}" if tail else ""))
        return None
    finally:
        child.watch = None


def _loaded(message: dict, function: str, result: FunctionRun) -> bool:
    """True if the reply says ``function`` loaded (failures kept); else ``result.problem`` why not."""
    if message["type"] == "load_error":
        where = _cut(message.get("where") or "the submission", 200)
        result.problem = (f"loading {where} raised {_cut(message.get('message'), MESSAGE_CHARACTERS)}\n"
                          f"{str(message.get('traceback', ''))[-1500:]}")
        return False
    if message["type"] == "missing":
        result.problem = f"the submission does not define {function}()"
        return False
    failures = message.get("failures")
    if isinstance(failures, list):   # statements that raised while loading (they cost nothing here)
        result.load_failures = [_cut(f"{f.get('where')}, line {f.get('line')}: {f.get('message')}", 300)
                                for f in failures[:20] if isinstance(f, dict)]
    return True


def _run_case_in_child(child, case, references, callbacks_for, limits, result, budgets,
                       wall_scale) -> bool:
    """Run ``case`` into ``result.runs``; False if a limit stopped it or the child is lost."""
    run = CaseRun(case["id"])
    result.runs[case["id"]] = run
    run.budget = budgets.get(case["id"], limits.case_cpu_seconds)
    guard = limits.wall_guard(run.budget) * wall_scale
    start = time.monotonic()
    deadline = start + guard
    callables = Callables(references, callbacks_for(case))
    meter = CaseMeter(child.clock, run.budget)
    child.watch = meter.check
    try:
        # SIGALRM and SIGPROF also end the grader's own work for the child
        with _time_limit(deadline), _cpu_limit(run.budget):
            _receive_answer(child, case, run, callables, meter, deadline)
    except CaseTimeout as stop:   # CpuExhausted too
        _stopped(run, meter, stop, guard, result, start)
        return False
    except ChildGone as gone:
        run.error = str(gone) if isinstance(gone, MessageOverLimit) else f"the grader lost the submission: {gone}"
        if "SIGXCPU" in str(gone):   # RLIMIT_CPU: the kernel's count, past every budget
            _stopped(run, meter, CpuExhausted(), guard, result, start)
        run.seconds = time.monotonic() - start
        run.cpu_seconds = meter.cpu_seconds()
        return False
    finally:
        child.watch = None
    run.seconds = time.monotonic() - start
    run.cpu_seconds = meter.cpu_seconds()
    return True


def _receive_answer(child, case, run: CaseRun, callables, meter: CaseMeter, deadline: float):
    """Serve the child's calls until it answers ``case``; its result or error into ``run``."""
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
            decode_answer(message)   # in the case's time: decoding is the grader's work for it
            meter.check()   # an answer after the budget does not count
            run.output = _cut(message.get("output", ""), OUTPUT_CHARACTERS)
            if kind == "result":
                run.message = message
            else:
                run.error = (f"raised {_cut(message.get('message'), MESSAGE_CHARACTERS)}\n"
                             f"{str(message.get('traceback', ''))[-1200:]}")
            return
        else:
            raise ChildGone(f"sent {_cut(kind, 100)!r} in the middle of a case")


def _stopped(run: CaseRun, meter: CaseMeter, stop: CaseTimeout, guard: float,
             result: FunctionRun, start: float):
    """A case stopped by a limit: over its CPU budget (fails), a hang (fails) or load (not graded)."""
    run.seconds = time.monotonic() - start
    run.cpu_seconds = meter.cpu_seconds()
    run.idle_seconds = meter.idle_seconds()
    if isinstance(stop, CpuExhausted) or run.cpu_seconds >= run.budget:
        run.out_of_budget = True
        run.error = (f"used more than its CPU budget of {run.budget:.3g} s "
                     f"(stopped at {run.cpu_seconds:.3g} s of CPU time)")
        result.charged += run.cpu_seconds
    elif run.idle_seconds > IDLE_SHARE * run.seconds:
        run.error = (f"hung: stopped after {run.seconds:.3g} s of wall time, {run.idle_seconds:.3g} s "
                     f"of them waiting without computing (sleep, input, a lock?); "
                     f"CPU used {run.cpu_seconds:.3g} s of its {run.budget:.3g} s budget")
        result.charged += run.cpu_seconds + run.idle_seconds
    else:
        run.busy = True
        run.error = (f"{BUSY} (stopped by the {guard:.3g} s wall guard with {run.cpu_seconds:.3g} s of "
                     f"its {run.budget:.3g} s CPU budget used)")
