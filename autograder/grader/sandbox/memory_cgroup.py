"""One memory limit for all of a submission's processes: a cgroup per grading child.

RLIMIT_AS bounds each process's address space, not the memory it holds
outside it (memfd, SysV shared memory, tmpfs files). So the grader puts each
child (bubblewrap, the child and all they start) into a cgroup of its own
whose memory limit counts all of it: ``create(limit_bytes, processes)``
returns a ``SubmissionCgroup`` (or None), in the place ``find_place`` probes
once per process (cgroup v1, cgroup v2, or ``systemd-run --user --scope``).
Where none works, or ``KIN_MEMORY_CGROUP=off``, there is no cgroup and the
seccomp filter refuses memfd_create instead (``sandbox/seccomp.py``).

An OOM kill in the cgroup is the submission's failure (``exhausted`` gives its
feedback line); ``remove`` ends what is left and removes the cgroup; stale
cgroups of a killed grader are removed by the next one.
Standard library only (this folder is also mounted into the sandbox as
``grader_child``; nothing there uses this module).

Design notes: docs/internals.md, section autograder/grader/sandbox/memory_cgroup.py.
"""
from __future__ import annotations

import functools
import os
import secrets
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

VARIABLE = "KIN_MEMORY_CGROUP"       # "off": no cgroup, the seccomp fallback (tests force it so)
PREFIX = "kin-grader-"               # the children's cgroups: kin-grader-<grader pid>-<random>
AREA = "kin-grader"                  # cgroup v2: the folder the children's cgroups go in
LEAF = "kin-grader-leaf"             # cgroup v2 in a container: where the root's processes go
REMOVE_SECONDS = 5.0                 # how long remove() waits for killed processes to leave
MB = 2**20


@dataclass(frozen=True)
class Place:
    """Where this grader makes the cgroups of its children.

    Attributes
    ----------
    kind : str
        "cgroup v1", "cgroup v2" or "systemd-run --user".
    memory : Path or None
        The folder the memory cgroups are made in; None for systemd-run,
        where systemd makes the scope.
    pids : Path or None
        The folder of the pids cgroups (cgroup v1: another hierarchy;
        cgroup v2: ``memory`` itself, when pids is enabled there); None
        where there is none.
    """
    kind: str
    memory: Path | None
    pids: Path | None = None


def disabled() -> bool:
    """Did the TA (or a test) switch the cgroup off (KIN_MEMORY_CGROUP=off)?"""
    return os.environ.get(VARIABLE, "").lower() == "off"


def place() -> Place | None:
    """Where children's cgroups go here; None: nowhere (see ``why_not``), or switched off."""
    return None if disabled() else find_place()[0]


def why_not() -> str:
    """Why there is no cgroup here, in a few words for the sandbox check."""
    if disabled():
        return f"switched off ({VARIABLE}=off)"
    found, reason = find_place()
    return "" if found else reason


def description(limit_bytes: int, memfd_refused: bool, uncounted: str | None = None) -> str:
    """The memory part of ``runner.sandbox_description()``.

    Parameters
    ----------
    limit_bytes : int
        The cgroup's limit (``runner.Limits.submission_memory_bytes``).
    memfd_refused : bool
        Without a cgroup: does the seccomp filter refuse memfd_create here?
    uncounted : str or None
        Without a cgroup: RAM-backed files the child may fill that no size bounds.
    """
    found = place()
    if found is not None:
        return (f"memory: cgroup memory.max={limit_bytes // MB} MB for the submission "
                f"(all its processes together; {found.kind})")
    if not memfd_refused:
        return "memory: per-process limit only (no seccomp filter: memfd_create is not refused)"
    return "memory: per-process limit, memfd_create refused" + (f" ({uncounted} not counted)"
                                                                if uncounted else "")


def create(limit_bytes: int, processes: int) -> SubmissionCgroup | None:
    """A new cgroup for one child, or None where there is no place or making it failed
    (the child then runs without one, and the runner refuses memfd_create)."""
    found = place()
    if found is None:
        return None
    _remove_stale(found)
    try:
        return SubmissionCgroup(found, limit_bytes, processes)
    except OSError:
        return None


def _remove_stale(found: Place):
    """Remove the cgroups of graders that were killed before they could (their pid is
    gone): first SIGKILL what is left in them, a submission's processes."""
    for folder in {found.memory, found.pids} - {None}:
        for stale in folder.glob(PREFIX + "*"):
            owner = stale.name[len(PREFIX):].split("-", 1)[0]
            if not owner.isdigit() or Path(f"/proc/{owner}").exists():
                continue
            for pid in _words(stale / "cgroup.procs"):
                try:
                    os.kill(int(pid), signal.SIGKILL)
                except (OSError, ValueError):
                    pass
            try:
                stale.rmdir()
            except OSError:    # its processes have not quite left: the next child's turn
                pass


# ---- finding the place --------------------------------------------------------------------

@functools.lru_cache(maxsize=None)
def find_place() -> tuple[Place | None, str]:
    """(where children's cgroups go, how it was found) or (None, why none): probed once.

    Tries cgroup v1, then v2, then (not root) systemd-run --user; each is
    checked by making a cgroup with a limit and removing it again.
    """
    reasons = []
    for label, attempt in (("v1", _v1_place), ("v2", _v2_place), ("systemd-run", _systemd_place)):
        try:
            found, reason = attempt()
        except (OSError, ValueError, IndexError) as error:   # a file of /proc or a cgroup unlike ours
            found, reason = None, f"{label}: {error}"
        if found is not None:
            return found, reason
        reasons.append(reason)
    return None, "; ".join(reasons)


def _mounts() -> list[tuple[str, Path, str, set[str]]]:
    """(mount root, mount point, file system type, super options) of each cgroup mount."""
    found = []
    for line in Path("/proc/self/mountinfo").read_text().splitlines():
        fields = line.split()
        dash = fields.index("-")
        kind, options = fields[dash + 1], set(fields[dash + 3].split(","))
        if kind in ("cgroup", "cgroup2"):
            point = fields[4].encode().decode("unicode_escape")   # "\040" is a space
            found.append((fields[3], Path(point), kind, options))
    return found


def _own_cgroups() -> dict[str, str]:
    """The grader's cgroup paths: {controller: path} (v1), {"": path} (v2), from /proc/self/cgroup."""
    own = {}
    for line in Path("/proc/self/cgroup").read_text().splitlines():
        _, controllers, path = line.split(":", 2)
        for controller in controllers.split(",") if controllers else [""]:
            own[controller] = path
    return own


def _folder(mount_root: str, mount_point: Path, path: str) -> Path | None:
    """The folder of cgroup ``path`` under a mount of ``mount_root``; None if not in view."""
    if mount_root == "/":
        return mount_point / path.lstrip("/")
    if path == mount_root or path.startswith(mount_root + "/"):
        return mount_point / path[len(mount_root):].lstrip("/")
    return None


def _words(path: Path) -> list[str]:
    try:
        return path.read_text().split()
    except OSError:
        return []


def _write(path: Path, text: str):
    with open(path, "w") as file:
        file.write(text)


def _v1_place() -> tuple[Place | None, str]:
    own = _own_cgroups()
    folders = {}
    for root, point, kind, options in _mounts():
        for controller in ("memory", "pids"):
            if kind == "cgroup" and controller in options and controller in own:
                folders[controller] = _folder(root, point, own[controller])
    memory = folders.get("memory")
    if memory is None:
        return None, "v1: no memory hierarchy in view"
    if not os.access(memory, os.W_OK):
        return None, f"v1: {memory} is not writable here"
    pids = folders.get("pids")
    found = Place("cgroup v1", memory, pids if pids is not None and os.access(pids, os.W_OK) else None)
    _probe(found)
    return found, f"v1: under {memory}"


def _v2_place() -> tuple[Place | None, str]:
    own = _own_cgroups().get("")
    mount = next(((root, point) for root, point, kind, _ in _mounts() if kind == "cgroup2"), None)
    if own is None or mount is None:
        return None, "v2: no cgroup2 mount"
    folder = _folder(*mount, own)
    if folder is None:
        return None, "v2: the grader's cgroup is not in view"
    top = mount[1]
    for above in [folder, *folder.parents]:
        if "memory" in _words(above / "cgroup.subtree_control") and os.access(above, os.W_OK):
            return _v2_area(above)
        if above == top:
            break
    if (folder == top and "memory" in _words(top / "cgroup.controllers")
            and os.access(top / "cgroup.subtree_control", os.W_OK)):
        _move_processes_to_leaf(top)
        return _v2_area(top)
    return None, "v2: no cgroup above the grader's enables memory for its children, writable here"


def _move_processes_to_leaf(top: Path):
    """Container: move every process of cgroup ``top`` into top/LEAF, then enable
    memory (and pids) for top's children (allowed only once it holds no process)."""
    leaf = top / LEAF
    leaf.mkdir(exist_ok=True)
    wanted = " ".join(f"+{name}" for name in ("memory", "pids") if name in _words(top / "cgroup.controllers"))
    for _ in range(10):   # again, for processes started meanwhile
        for pid in _words(top / "cgroup.procs"):
            try:
                _write(leaf / "cgroup.procs", pid)
            except OSError:   # gone already
                pass
        try:
            _write(top / "cgroup.subtree_control", wanted)
            return
        except OSError:    # EBUSY: a process is still (or again) in top
            continue
    raise OSError(f"could not empty {top} to enable memory for its children")


def _v2_area(above: Path) -> tuple[Place | None, str]:
    """The folder AREA in ``above``, with memory (and pids) enabled for its children."""
    area = above / AREA
    area.mkdir(exist_ok=True)
    available = _words(area / "cgroup.controllers")
    wanted = [name for name in ("memory", "pids") if name in available]
    missing = [name for name in wanted if name not in _words(area / "cgroup.subtree_control")]
    if missing:
        _write(area / "cgroup.subtree_control", " ".join(f"+{name}" for name in missing))
    found = Place("cgroup v2", area, area if "pids" in wanted else None)
    _probe(found)
    return found, f"v2: under {area}"


def _probe(found: Place):
    """Make a cgroup in ``found`` with a limit and remove it (OSError if that fails)."""
    SubmissionCgroup(found, 64 * MB, 8).remove()


def _systemd_run() -> str | None:
    return shutil.which("systemd-run")


# What the probe's scope shows of itself: its memory.max, as the kernel has it.
_SCOPE_PROBE = ("import pathlib; line = open('/proc/self/cgroup').read().split('0::', 1)[1].split()[0]; "
                "print(pathlib.Path('/sys/fs/cgroup' + line, 'memory.max').read_text().strip())")


def _systemd_place() -> tuple[Place | None, str]:
    if os.geteuid() == 0:
        return None, "systemd-run --user: not for root"
    path = _systemd_run()
    if path is None:
        return None, "systemd-run --user: not installed"
    found = Place("systemd-run --user", None)
    command = SubmissionCgroup(found, 64 * MB, 8).wrap([sys.executable, "-c", _SCOPE_PROBE])
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=20)
    except (OSError, subprocess.TimeoutExpired) as error:
        return None, f"systemd-run --user: {error}"
    if done.returncode != 0 or done.stdout.strip() != str(64 * MB):
        return None, ("systemd-run --user: no user systemd that delegates memory here "
                      f"({(done.stderr or done.stdout).strip()[-200:]})")
    return found, "systemd-run --user: a scope per child"


# ---- one child's cgroup ---------------------------------------------------------------------

class SubmissionCgroup:
    """The cgroup of one grading child: made here, joined by the child, removed by ``remove``.

    Parameters
    ----------
    place : Place
        Where to make it (``find_place``).
    limit_bytes : int
        The memory limit of all its processes together (``runner.Limits.submission_memory_bytes``).
    processes : int
        Most processes and threads in it (pids.max), where there is a pids cgroup.

    Raises OSError if the cgroup cannot be made (what was made is removed).
    """

    def __init__(self, place: Place, limit_bytes: int, processes: int):
        self.place, self.limit_bytes, self.processes = place, limit_bytes, processes
        self.name = f"{PREFIX}{os.getpid()}-{secrets.token_hex(4)}"
        self.folders: list[Path] = []   # made here: the memory cgroup first, then pids (v1)
        self._pid = None                # systemd-run: the child, whose cgroup is the scope
        self._procs: list[bytes] = []   # the cgroup.procs files the child joins
        if place.memory is None:
            return
        try:
            self._make(place.memory, self._memory_settings(place.kind))
            if place.pids is not None and place.pids != place.memory:
                self._make(place.pids, {"pids.max": str(processes)})
        except OSError:
            self.remove()
            raise
        # the child writes "0" (itself) into each, between fork and exec: paths ready now
        self._procs = [os.fsencode(folder / "cgroup.procs") for folder in self.folders]

    def _memory_settings(self, kind: str) -> dict[str, str]:
        limit = str(self.limit_bytes)
        if kind == "cgroup v1":   # memsw: memory plus swap, set after the memory limit (>= it)
            return {"memory.limit_in_bytes": limit, "memory.memsw.limit_in_bytes?": limit}
        settings = {"memory.max": limit, "memory.swap.max?": "0", "memory.oom.group": "1"}
        if self.place.pids == self.place.memory:
            settings["pids.max"] = str(self.processes)
        return settings

    def _make(self, parent: Path, settings: dict[str, str]):
        """mkdir parent/name and write its settings ("name?": only where the file exists)."""
        folder = parent / self.name
        folder.mkdir()
        self.folders.append(folder)
        for name, value in settings.items():
            optional = name.endswith("?")
            path = folder / name.rstrip("?")
            if optional and not path.exists():
                continue
            _write(path, value)

    def join(self):
        """Move this process into the cgroup: called in the child between fork and exec,
        before it gives up root (so only os calls, no allocation to speak of)."""
        for path in self._procs:
            fd = os.open(path, os.O_WRONLY)
            try:
                os.write(fd, b"0")
            finally:
                os.close(fd)

    def wrap(self, command: list[str]) -> list[str]:
        """``command`` as it is to be started: in a systemd scope for systemd-run, else unchanged."""
        if self.place.memory is not None:
            return command
        return [_systemd_run() or "systemd-run", "--user", "--scope", "--quiet", "--collect",
                f"--unit={self.name}", "-p", f"MemoryMax={self.limit_bytes}", "-p", "MemorySwapMax=0",
                "-p", f"TasksMax={self.processes}", "--", *command]

    def started(self, pid: int):
        """The child's pid (systemd-run: its scope's cgroup is found from it)."""
        self._pid = pid

    def _memory_folder(self) -> Path | None:
        if self.folders:
            return self.folders[0]
        if self._pid is None:
            return None
        try:   # systemd-run moves itself into the scope, then execs the child
            line = Path(f"/proc/{self._pid}/cgroup").read_text().split("0::", 1)[1].split()[0]
        except (OSError, IndexError):
            return None
        if not line.endswith(f"/{self.name}.scope"):
            return None
        self.folders = [Path("/sys/fs/cgroup" + line)]
        return self.folders[0]

    def oom_kills(self) -> int:
        """How many processes the kernel killed in the cgroup for want of memory."""
        folder = self._memory_folder()
        if folder is None:
            return 0
        name = "memory.oom_control" if self.place.kind == "cgroup v1" else "memory.events"
        words = _words(folder / name)   # "... oom_kill N ..."
        for key, value in zip(words, words[1:]):
            if key == "oom_kill" and value.isdigit():
                return int(value)
        return 0

    def exhausted(self) -> str | None:
        """The case's feedback line if the kernel killed one of its processes at the
        cgroup's limit (then the submission is ended: ``kill_all``), else None."""
        if self.oom_kills() == 0:
            return None
        return (f"used more than {self.limit_bytes // MB} MB in all its processes together "
                "(the submission's memory limit: the kernel stopped it)")

    def pids(self) -> list[int]:
        """The processes in the cgroup now."""
        pids = set()
        for folder in self.folders:
            pids.update(int(pid) for pid in _words(folder / "cgroup.procs") if pid.isdigit())
        return sorted(pids)

    def kill_all(self):
        """SIGKILL every process in the cgroup (cgroup.kill where the kernel has it)."""
        for folder in self.folders:
            kill = folder / "cgroup.kill"
            if kill.exists():
                try:
                    _write(kill, "1")
                except OSError:
                    pass
        for pid in self.pids():
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:   # gone already
                pass

    def remove(self) -> bool:
        """End what is left in the cgroup and remove it (systemd removes its scope
        itself). True if nothing is left; waits up to REMOVE_SECONDS for the
        killed processes to leave."""
        end = time.monotonic() + REMOVE_SECONDS
        while True:
            self.kill_all()
            if not self.pids() or time.monotonic() > end:
                break
            time.sleep(0.01)
        if self.place.memory is None:
            return not self.pids()
        left = []
        for folder in reversed(self.folders):
            while True:
                try:
                    folder.rmdir()
                    break
                except FileNotFoundError:
                    break
                except OSError:   # EBUSY: a process has not quite left yet
                    if time.monotonic() > end:
                        left.append(folder)
                        break
                    time.sleep(0.01)
        self.folders = left
        return not left
