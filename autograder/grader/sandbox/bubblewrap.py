"""The grading child's sandbox: bubblewrap's command line, the child's uid, the mode.

``sandbox_mode()`` is 'bubblewrap', or 'limits-only' where the TA asked for it
(KIN_SANDBOX=limits-only, the CLI's --unsandboxed); where bubblewrap does not
work and limits-only was not asked for it raises SandboxUnavailable with the
reason (``sandbox/probe.py``): no sandbox, no grade. ``_bwrap_command`` is the
child's bwrap command (no network, no capabilities, read-only system and
/proc, its own small /tmp and process tree, an empty environment, none of the
grader's files in view); ``sandbox_uid`` the base of the children's own uids
under a root grader; ``sandbox_description()`` says in one sentence what
confined the submissions here (docs/security.md, "The sandbox").
"""
from __future__ import annotations

import compileall
import functools
import os
import platform
import secrets
import subprocess
import sys
from pathlib import Path

from ..limits import Limits
from . import memory_cgroup
from . import probe as sandbox_probe
from .probe import LIMITS_ONLY_NOTICE, SandboxUnavailable
from .seccomp import SECCOMP_ARCHES, seccomp_filter, seccomp_works

PACKAGE = Path(__file__).resolve().parents[1]   # autograder/grader
KINLIB = PACKAGE.parents[1] / "kinlib"
CHILD_PACKAGE = PACKAGE / "sandbox"


def bubblewrap() -> str | None:
    """Path of bwrap if it is installed and works here, else None (``sandbox/probe.py``)."""
    found = sandbox_probe.probe()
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


# ---- defence in depth: a uid of its own (the seccomp filter: seccomp.py) --------------
SANDBOX_UID_BASE = 2**30


def sandbox_uid() -> int | None:
    """The base of the children's uids when the grader is root, else None.

    The child never runs as root: when the grader is root, each child gets a
    uid of its own, SANDBOX_UID_BASE + a number unique among the live
    children, with no passwd entry, no groups and no files. So it cannot write
    anything only root may write (/proc/sys, the grader's files), cannot signal
    the grader or another child, and RLIMIT_NPROC, which Linux does not enforce
    for root, bounds its processes and threads (a fork bomb; and pids.max of the
    child's cgroup where the grader can make one, ``memory_cgroup.py``). When the
    grader is not root, the child keeps the grader's uid (and RLIMIT_NPROC counts
    all of that user's processes).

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
_PROBE = None        # the sandbox_probe.Probe behind _BWRAP


def bubblewrap_works() -> bool:
    """Does bubblewrap work here (probed once per process)?"""
    global _BWRAP, _PROBE
    if _BWRAP == "unknown":
        _PROBE = sandbox_probe.probe()
        _BWRAP = _PROBE.path if _PROBE.works else None
    return _BWRAP is not None


def sandbox_mode() -> str:
    """'limits-only' where the TA asked for it (KIN_SANDBOX=limits-only, the CLI's
    --unsandboxed), else 'bubblewrap'.

    Raises SandboxUnavailable (its message: why, and what to do) when
    bubblewrap does not work here and limits-only was not asked for.
    """
    if sandbox_probe.limits_only_requested():
        return "limits-only"
    if not bubblewrap_works():
        raise SandboxUnavailable(sandbox_probe.explain(_PROBE))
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


def system_binds() -> list[str]:
    """bwrap options for /lib, /lib64, /bin and /sbin as the host has them: a symlink
    where the host's is one (a merged /usr), else a read-only bind (the child and the
    nbgrader kernel's sandbox alike)."""
    options = []
    for name in ("lib", "lib64", "bin", "sbin"):
        top = Path("/") / name
        if top.is_symlink():
            options += ["--symlink", os.readlink(top), str(top)]
        elif top.is_dir():
            options += ["--ro-bind", str(top), str(top)]
    return options


@functools.lru_cache(maxsize=None)
def compile_child_code() -> None:
    """Byte-compile kinlib and the child package once per grader, where they are writable.

    The sandbox is read-only and its Python writes no bytecode, so a module the
    grader never imports itself (the child, the zygote) would be compiled from
    source again in every child: about a second per submission on a fresh
    clone. Compiled here, every child loads it. A read-only install compiles
    nothing and the children compile, as before.
    """
    for folder in (KINLIB, CHILD_PACKAGE):
        try:
            compileall.compile_dir(folder, quiet=2, workers=1)
        except OSError:   # not ours to write: the children compile, as they did before
            pass


def _bwrap_command(submission: Path, fds, limits: Limits, memory_cgroup: bool = False,
                   zygote: bool = False) -> list[str]:
    """The bwrap command line of a child (``memory_cgroup``: it will run in a memory
    cgroup, so the seccomp filter may let memfd_create through; ``zygote``: the
    submission's zygote, ``sandbox/forks.py``, which keeps the sandbox's root uid
    and gives each child it forks a uid of its own).

    Notes
    -----
    --cap-drop ALL: started by root, bwrap would otherwise leave the child
    every capability in its namespaces, and with CAP_SYS_ADMIN the child can
    remount the read-only binds writable (mount(MS_REMOUNT | MS_BIND)) and
    write the grader's own files (autograder/grader/sandbox, kinlib) on the host.
    --remount-ro /proc: the child may be uid 0 of the host (a grader run as
    root with a bwrap older than 0.5, see below), and the kernel
    lets uid 0 write /proc/sys by file mode alone, capabilities or not
    (kernel.core_pattern = "|program" runs a program as root on the host);
    bwrap covers /proc/sys only if access(W_OK) on the folder succeeds, and
    the folder is mode 0555, so it may not. A read-only /proc also keeps the
    child from writing a uid_map for a nested user namespace.
    --size, and --remount-ro for / and /dev: every tmpfs is RAM of the host;
    the child may write only /tmp and /dev/shm, each up to a size.

    The child's own uid (``sandbox_uid``): bwrap itself stays root to
    set up the mounts; grader_child.confine, first in the sandbox, switches
    to the uid (for that alone it keeps CAP_SETUID and CAP_SETGID, which go
    with the switch) and loads the seccomp filter before it execs the child.
    The uid is random: the child's pid is not known yet, and bubblewrap's
    pid namespace hides it. Without root, bwrap makes a user namespace; with
    --disable-userns the child cannot make another one.
    As root, no user namespace (--unshare-all would make one mapping uid 0
    to the host's 0, where the switch is impossible): the other namespaces
    one by one, and new ones are the seccomp filter's to refuse.
    The child's uid owns no folder: /tmp and /dev/shm must be open to all
    (sticky), and so must the mount points bwrap makes (bubblewrap >= 0.5).
    """
    def size(limit):   # for the next --tmpfs
        return ["--size", str(limit)] if bwrap_sizes_tmpfs(_BWRAP) else []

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
    command += system_binds()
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


