"""The seccomp filter of the grading child, and whether this kernel applies it.

``seccomp_filter`` builds it as classic BPF (x86_64 and aarch64; None
elsewhere): it refuses new namespaces, mounts, ptrace, bpf, keyrings,
io_uring and modules, SysV shared memory and IPC, memfds where no memory
cgroup counts them, and signals to ``grader_pids`` (limits-only mode).
The child loads it in ``sandbox/confine.py``; ``seccomp_works`` probes once
per process that this kernel loads it and that it refuses what it should.
"""
from __future__ import annotations

import functools
import os
import platform
import struct
import subprocess
import sys
from pathlib import Path

CHILD_PACKAGE = Path(__file__).resolve().parent   # sandbox/: the child's package, with confine.py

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

