"""The kernel ``nbgrader autograde`` runs submissions in: ipykernel inside bubblewrap.

nbgrader runs every submitted notebook in a kernel as the TA's user (often
root). ``course init`` installs a kernelspec (``install_kernelspec``, named
``KERNEL_NAME``) whose command is this launcher::

    python -m autograder.grader.sandbox_kernel --mode bubblewrap -f {connection_file}

and makes nbgrader use it (``config_lines``). The launcher starts ipykernel in
the grader's own bubblewrap sandbox: no network, the system read-only, its own
uid and seccomp filter when the TA is root. The kernel sees, read-only, the
notebook's folder, ``kinlib``, ``autograder``, ``data/`` and the course's rigs;
nothing else of the TA's machine. It talks to nbgrader over Unix sockets in a
private folder per kernel (``ipc_prefix``, ``INSIDE``).
Assumed: bubblewrap works (``sandbox_check``); otherwise ``course init`` refuses
unless the TA asks for limits only (``--unsandboxed``: ``--mode limits-only``).
It does not hide the reference from the student's code (docs/security.md).
Design notes: docs/internals.md, section autograder/grader/sandbox_kernel.py.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import resource
import secrets
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

from kinlib.course_data import ENVIRONMENT_VARIABLE as COURSE_DATA_VARIABLE
from kinlib.course_data import course_data_path

from . import sandbox_check
from .limits import Limits
from .sandbox import bubblewrap, seccomp
from .sandbox_check import SandboxUnavailable

KERNEL_NAME = "kinematics-sandbox"
DISPLAY_NAME = "Python 3 (kinematics workbook, sandboxed for autograding)"
MODES = ("bubblewrap", "limits-only")
REPO = Path(__file__).resolve().parents[2]   # the folder holding autograder/ and kinlib/
INSIDE = "/sandbox/kernel"                   # the kernel's private folder, inside the sandbox
# The kernel imports ipykernel, numpy and the grader, runs a whole notebook and keeps
# a dozen threads (each with a malloc arena): more room than one grading child. Seen
# here: 1.2 GB of address space and 170 MB resident at most, for notebooks 05 and 07.
KERNEL_LIMITS = dataclasses.replace(Limits(), memory_bytes=4 * 2**30, open_files=1024,
                                    processes=256)
# A Unix socket's path holds at most 107 bytes (sun_path); nbgrader connects to IP-PORT.
SOCKET_PATH_BYTES = 107
# What the kernel keeps of the host's environment (nbgrader sets NBGRADER_EXECUTION,
# which keeps the workbook's demos off the student's functions while autograding).
PASSED_VARIABLES = ("NBGRADER_EXECUTION", "OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")


# ---- what course init installs ----------------------------------------------------

def mode_for(unsandboxed: bool = False) -> str:
    """The kernel's mode for a new course: "limits-only" where the TA asked for it
    (``unsandboxed``, the --unsandboxed of course init, or KIN_SANDBOX=limits-only),
    else "bubblewrap"; SandboxUnavailable (why, the fix and the opt-in) where
    bubblewrap does not work here and limits-only was not asked for."""
    if unsandboxed or sandbox_check.limits_only_requested():
        return "limits-only"
    _bwrap()
    return "bubblewrap"


def ipc_prefix(course_root: Path) -> Path:
    """The ``ip`` prefix of the kernels' Unix sockets in the course at ``course_root``."""
    return Path(course_root) / "home" / "ipc" / "kernel"


def check_ipc_prefix(prefix: Path):
    """Raise ValueError if sockets ``PREFIX-PORT`` would not fit a Unix socket's path."""
    longest = len(os.fsencode(f"{prefix}-99999"))
    if longest > SOCKET_PATH_BYTES:
        raise ValueError(f"{prefix.parents[2]}: the course folder's path is too long for the "
                         f"kernel's Unix sockets ({longest} bytes in {prefix}-PORT, at most "
                         f"{SOCKET_PATH_BYTES}); choose a shorter DIR")


def kernelspec(mode: str) -> dict:
    """The kernel.json of the sandboxed kernel in ``mode`` (one of ``MODES``)."""
    if mode not in MODES:
        raise ValueError(f"kernelspec: mode must be one of {MODES}, got {mode!r}")
    return {
        "argv": [os.path.abspath(sys.executable), "-m", "autograder.grader.sandbox_kernel",
                 "--mode", mode, "-f", "{connection_file}"],
        "display_name": DISPLAY_NAME + (" (LIMITS ONLY)" if mode == "limits-only" else ""),
        "language": "python",
        "interrupt_mode": "signal",
        # the launcher imports this checkout's autograder, the one course init ran from
        "env": {"PYTHONPATH": str(REPO)},
        "metadata": {"debugger": False},
    }


def install_kernelspec(kernels: Path, mode: str) -> Path:
    """Write ``kernels/KERNEL_NAME/kernel.json`` for ``mode``; returns its folder."""
    folder = Path(kernels) / KERNEL_NAME
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "kernel.json").write_text(json.dumps(kernelspec(mode), indent=1) + "\n")
    return folder


def config_lines(jupyter_data: Path, prefix: Path) -> str:
    """The lines of nbgrader_config.py that make autograde run in the sandboxed kernel
    installed in ``jupyter_data/kernels``, its sockets at ``prefix-PORT``."""
    return (
        "# Autograde runs each notebook in the sandboxed kernel (autograder/grader/sandbox_kernel.py):\n"
        f"c.Execute.kernel_name = {KERNEL_NAME!r}\n"
        "c.KernelManager.transport = 'ipc'   # Unix sockets: the kernel has no network\n"
        f"c.KernelManager.ip = {str(prefix)!r}\n"
        "# ... found from any shell, not only with JUPYTER_DATA_DIR set to the course's:\n"
        "import os\n"
        f"os.environ['JUPYTER_PATH'] = os.pathsep.join(filter(None, [{str(jupyter_data)!r}, "
        "os.environ.get('JUPYTER_PATH')]))\n")


# ---- thin wrappers of the runner's sandbox (so that its rules are the kernel's too) ----

def _bwrap() -> str:
    """bwrap's path; SandboxUnavailable (why, and the fix) where it does not work."""
    if not bubblewrap.bubblewrap_works():
        raise SandboxUnavailable(sandbox_check.explain(bubblewrap._PROBE))
    return bubblewrap._BWRAP


def _accepts(bwrap: str, *options: str) -> bool:
    return bubblewrap._bwrap_accepts(bwrap, *options)


def _sized(bwrap: str, limit: int) -> list[str]:
    """``--size LIMIT`` for the next --tmpfs, where this bwrap has it."""
    return ["--size", str(limit)] if bubblewrap.bwrap_sizes_tmpfs(bwrap) else []


def _mount_point_folders(targets) -> list[str]:
    return bubblewrap._mount_point_folders(targets)


def _base_environment(python_path: str) -> dict:
    return bubblewrap._child_environment(python_path)


# ---- the sandbox ------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class Confinement:
    """Who the kernel runs as, and with what, in the sandbox.

    Attributes
    ----------
    uid : int
        Its own uid (root grader), or -1: the TA's, in a user namespace.
    seccomp : bytes or None
        The grader's seccomp filter (``sandbox/seccomp.py``), where it works.
    """
    uid: int
    seccomp: bytes | None


def confinement(bwrap: str) -> Confinement:
    """As ``bubblewrap._bwrap_command`` decides it: a random uid above SANDBOX_UID_BASE when
    the TA is root and bwrap can open its mount points (--perms), and the filter."""
    # (not bubblewrap.sandbox_uid(): that one follows KIN_SANDBOX, and this kernel is bubblewrap's)
    own = os.geteuid() == 0 and _accepts(bwrap, "--perms", "1777", "--tmpfs", "/tmp")
    uid = bubblewrap.SANDBOX_UID_BASE + secrets.randbelow(2**29) if own else -1
    return Confinement(uid, seccomp.seccomp_filter() if seccomp.seccomp_works() else None)


def read_only_folders(cwd: Path) -> list[Path]:
    """What the kernel reads, at the host's paths: the Python installation, the grader's
    ``kinlib``, ``autograder`` and ``data/``, the course's rigs, and ``cwd`` (the notebook's
    folder); ``cwd`` is left out when it is ``/``."""
    folders = [Path(prefix) for prefix in sorted({sys.base_prefix, sys.prefix})]
    folders += [REPO / name for name in ("autograder", "kinlib", "data")]
    rigs = course_data_path()
    if rigs.is_dir():
        folders.append(rigs.resolve())
    if cwd != Path("/"):
        folders.append(cwd)
    return [folder for folder in dict.fromkeys(folders) if folder.is_dir()]


def kernel_environment() -> dict:
    """The kernel's environment: the grading child's (``bubblewrap._child_environment``),
    the grader and this checkout on its path, IPython's and matplotlib's state in the
    private /tmp, the course's rigs where the TA's side finds them, and ``PASSED_VARIABLES``."""
    env = _base_environment(os.pathsep.join([str(REPO), "/sandbox/lib"]))
    env.update(IPYTHONDIR="/tmp/ipython", MPLCONFIGDIR="/tmp/matplotlib",
               JUPYTER_RUNTIME_DIR="/tmp/jupyter-runtime")
    rigs = course_data_path()
    if rigs.is_dir():
        env[COURSE_DATA_VARIABLE] = str(rigs.resolve())
    elif os.environ.get(COURSE_DATA_VARIABLE):   # e.g. "none": the same rule inside
        env[COURSE_DATA_VARIABLE] = os.environ[COURSE_DATA_VARIABLE]
    for name in PASSED_VARIABLES:
        if name in os.environ:
            env[name] = os.environ[name]
    return env


def bwrap_command(bwrap: str, private: Path, cwd: Path, who: Confinement,
                  kernel_arguments: list[str]) -> list[str]:
    """The bwrap command that runs ipykernel in the sandbox (see the module's docstring).

    Parameters
    ----------
    bwrap : str
        bwrap's path (``_bwrap``).
    private : Path
        The kernel's own folder on the host (sockets, connection file), bound at INSIDE.
    cwd : Path
        The notebook's folder: bound read-only, the kernel's working directory.
    who : Confinement
        Its uid and seccomp filter (``confinement``).
    kernel_arguments : list of str
        Arguments for ipykernel after ``-f INSIDE/connection.json``.

    The options are the grading child's (``bubblewrap._bwrap_command``, whose comments
    say why each is there); the kernel differs in its binds and command only.
    """
    perms = ["--perms", "1777"] if _accepts(bwrap, "--perms", "1777", "--tmpfs", "/tmp") else []
    if who.uid >= 0:   # root: no user namespace; confine switches the uid, with these two caps
        unshare = ["--unshare-ipc", "--unshare-pid", "--unshare-net", "--unshare-uts",
                   "--unshare-cgroup-try"]
        caps = ["--cap-add", "CAP_SETUID", "--cap-add", "CAP_SETGID"]
    else:
        unshare, caps = ["--unshare-all"], []
        if _accepts(bwrap, "--unshare-user", "--disable-userns"):
            unshare += ["--unshare-user", "--disable-userns"]
    # No --new-session: nbgrader interrupts a cell by signalling the kernel's process group
    # (which a new session would leave); the sandbox has no terminal to inject into
    # (stdin /dev/null, output to a file, and jupyter_client starts a session of its own).
    command = [bwrap, *unshare, "--die-with-parent", "--clearenv",
               "--cap-drop", "ALL", *caps,
               "--ro-bind", "/usr", "/usr", "--proc", "/proc", "--remount-ro", "/proc",
               "--dev", "/dev", *perms, *_sized(bwrap, 2**20), "--tmpfs", "/dev/shm",
               "--remount-ro", "/dev",
               *perms, *_sized(bwrap, KERNEL_LIMITS.tmp_bytes), "--tmpfs", "/tmp"]
    command += bubblewrap.system_binds()
    folders = read_only_folders(cwd)
    binds = [("--ro-bind", str(folder), str(folder)) for folder in folders]
    binds += [("--ro-bind", str(bubblewrap.CHILD_PACKAGE), "/sandbox/lib/grader_child"),
              ("--bind", str(private), INSIDE)]
    if perms:   # bwrap makes missing mount points mode 0700: closed to the kernel's uid
        command += [option for folder in _mount_point_folders([target for _, _, target in binds])
                    for option in ("--perms", "0755", "--dir", folder)]
    command += [part for bind in binds for part in bind]
    command += ["--chdir", str(cwd) if cwd in folders else "/tmp"]
    for key, value in kernel_environment().items():
        command += ["--setenv", key, value]
    command += ["--remount-ro", "/"]
    python = os.path.abspath(sys.executable)
    confined = [python, "-s", "-m", "grader_child.confine", str(who.uid), str(who.uid),
                who.seccomp.hex() if who.seccomp else "-", "--"]
    kernel = [python, "-s", "-m", "ipykernel_launcher", "-f", f"{INSIDE}/connection.json",
              "--HistoryManager.hist_file=:memory:", *kernel_arguments]
    return command + confined + kernel


# ---- the launcher -----------------------------------------------------------------

PORTS = ("shell_port", "iopub_port", "stdin_port", "control_port", "hb_port")


class KernelSetupError(RuntimeError):
    """The connection file or the course's config cannot give a sandboxed kernel."""


def read_connection(path: Path) -> dict:
    """The connection file nbgrader's KernelManager wrote; KernelSetupError unless it is IPC."""
    try:
        info = json.loads(Path(path).read_text())
    except (OSError, ValueError) as error:
        raise KernelSetupError(f"{path}: cannot read the kernel's connection file: {error}") from error
    if info.get("transport") != "ipc" or not str(info.get("ip", "")).startswith("/"):
        raise KernelSetupError(
            f"{path}: transport {info.get('transport')!r}, ip {info.get('ip')!r}: the sandboxed kernel "
            "has no network, so nbgrader must talk to it over Unix sockets with an absolute path; "
            "the course's nbgrader_config.py needs c.KernelManager.transport = 'ipc' and "
            "c.KernelManager.ip = '<course>/home/ipc/kernel' (course init writes them)")
    return info


def _set_limits(limits, own_uid: bool):
    """Run in the launcher's child before exec: the resource limits (RLIMIT_NPROC only
    for a uid of its own: for the TA's uid it would count all the TA's processes), and
    SIGINT ignored by bwrap itself (nbgrader interrupts the whole process group;
    ipykernel handles SIGINT itself while it runs a cell)."""
    def apply():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        kinds = [(resource.RLIMIT_AS, limits.memory_bytes), (resource.RLIMIT_FSIZE, limits.file_bytes),
                 (resource.RLIMIT_NOFILE, limits.open_files), (resource.RLIMIT_CORE, 0)]
        if own_uid:
            kinds.append((resource.RLIMIT_NPROC, limits.processes))
        for kind, value in kinds:
            resource.setrlimit(kind, (value, value))
    return apply


def check_working_folder(cwd: Path, kernels_folders: list[Path]):
    """KernelSetupError if the notebook's folder ``cwd`` (bound into the sandbox) holds one
    of ``kernels_folders`` (the sockets' and connection file's): the kernel would see
    other kernels' keys. nbgrader runs a notebook in its own folder of autograded/."""
    for folder in kernels_folders:
        if folder == cwd or cwd in folder.parents:
            raise KernelSetupError(f"{cwd}: the notebook's folder holds {folder}, where kernels keep "
                                   "their sockets and keys; run the notebook from a folder of its own")


def _private_folder(info: dict, uid: int) -> tuple[Path, list[Path]]:
    """The kernel's own folder beside the socket prefix, its connection file inside (the
    ip pointing at INSIDE) and a link ``IP-PORT`` to each socket; ``(folder, links)``."""
    prefix = Path(info["ip"])
    try:
        private = Path(tempfile.mkdtemp(prefix=f"{prefix.name}-sandbox-", dir=prefix.parent))
    except OSError as error:
        raise KernelSetupError(f"{prefix.parent}: cannot make the kernel's socket folder there: "
                               f"{error}") from error
    inside = dict(info, ip=f"{INSIDE}/socket")
    (private / "connection.json").write_text(json.dumps(inside))
    os.chmod(private / "connection.json", 0o600)
    links = []
    try:
        for name in PORTS:
            link = Path(f"{prefix}-{info[name]}")
            link.symlink_to(private / f"socket-{info[name]}")
            links.append(link)
        if uid >= 0:
            for path in (private, private / "connection.json"):
                os.chown(path, uid, uid)
    except OSError as error:
        _clean_up(private, links)
        raise KernelSetupError(f"{prefix}-PORT: cannot link the kernel's sockets: {error}") from error
    return private, links


def _clean_up(private: Path, links: list[Path]):
    for link in links:
        if link.is_symlink() and os.readlink(link).startswith(str(private)):
            link.unlink(missing_ok=True)
    shutil.rmtree(private, ignore_errors=True)


def _tail(log, characters: int = 3000) -> str:
    """The last ``characters`` of the kernel's output, control characters escaped
    (it is the student's to write: no terminal escapes reach the TA's terminal)."""
    log.seek(0, os.SEEK_END)
    log.seek(max(0, log.tell() - characters))
    text = log.read().decode(errors="replace")
    return "".join(c if c.isprintable() or c == "\n" else repr(c)[1:-1] for c in text)


def launch(mode: str, connection_file: Path, kernel_arguments: list[str]) -> int:
    """Run the kernel for ``connection_file`` in ``mode``; its exit status."""
    if mode == "limits-only":   # exec: the kernel is nbgrader's child, as without the launcher
        command = [os.path.abspath(sys.executable), "-s", "-m", "ipykernel_launcher", "-f",
                   str(connection_file), "--HistoryManager.hist_file=:memory:", *kernel_arguments]
        _set_limits(KERNEL_LIMITS, own_uid=False)()
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        os.execv(command[0], command)
    bwrap = _bwrap()
    info = read_connection(connection_file)
    cwd = Path.cwd().resolve()
    check_working_folder(cwd, [Path(info["ip"]).parent, Path(connection_file).resolve().parent])
    who = confinement(bwrap)
    private, links = _private_folder(info, who.uid)
    try:
        command = bwrap_command(bwrap, private, cwd, who, kernel_arguments)
        with tempfile.TemporaryFile() as log:
            signal.signal(signal.SIGINT, lambda *_: None)   # an interrupt is for the kernel
            signal.signal(signal.SIGTERM, lambda *_: sys.exit(128 + signal.SIGTERM))   # clean up
            process = subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=log, stderr=log,
                                       env=_base_environment("/sandbox/lib"),
                                       preexec_fn=_set_limits(KERNEL_LIMITS, who.uid >= 0))
            try:
                status = process.wait()
            except BaseException:
                process.kill()
                process.wait()
                raise
            if status != 0:
                print(f"sandboxed kernel exited with status {status}; its last output:\n"
                      f"{_tail(log)}", file=sys.stderr)
            return status
    finally:
        _clean_up(private, links)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m autograder.grader.sandbox_kernel",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--mode", choices=MODES, required=True)
    parser.add_argument("-f", dest="connection_file", type=Path, required=True,
                        help="the connection file the KernelManager wrote")
    args, rest = parser.parse_known_args(argv)
    try:
        return launch(args.mode, args.connection_file, rest)
    except KernelSetupError as error:
        print(f"error: the sandboxed kernel did not start: {error}", file=sys.stderr)
        return 5
    except SandboxUnavailable as error:   # fail closed: no kernel, no grade
        print(f"error: the sandboxed kernel did not start: {error} (for nbgrader, that opt-in is "
              "made once, by `course init --unsandboxed`: this course's kernel is bubblewrap's)",
              file=sys.stderr)
        return 5


if __name__ == "__main__":
    sys.exit(main())
