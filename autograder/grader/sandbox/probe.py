"""Does bubblewrap work here? The probe, the opt-in, and the message for a TA.

``probe()`` runs bwrap once with the options the sandbox needs;
``explain(probe)`` says what failed, the likely cause, the fix and the opt-in
(``--unsandboxed`` or ``KIN_SANDBOX=limits-only``, after which every output
says ``LIMITS_ONLY_NOTICE``). ``autograder.grader.sandbox_check`` is the
command that prints it; ``bubblewrap.py`` asks it whether to grade at all.
Standard library only.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

VARIABLE = "KIN_SANDBOX"        # the environment's opt-in: KIN_SANDBOX=limits-only
LIMITS_ONLY = "limits-only"
LIMITS_ONLY_NOTICE = ("LIMITS-ONLY GRADING, NO SANDBOX (asked for with --unsandboxed or "
                      "KIN_SANDBOX=limits-only)")
# The options autograder.grader.sandbox.bubblewrap._bwrap_command needs (all in bubblewrap >= 0.2).
PROBE = ["--ro-bind", "/", "/", "--unshare-all", "--cap-drop", "ALL",
         "--proc", "/proc", "--remount-ro", "/proc", "true"]
OPT_IN = ("To grade anyway with resource limits only (student code can then read what this "
          "user can read, the reference included, and use the network), pass --unsandboxed "
          "or set KIN_SANDBOX=limits-only; every output will say so.")


class SandboxUnavailable(RuntimeError):
    """bubblewrap does not work here and limits-only grading was not asked for: no grade."""


@dataclass(frozen=True)
class Probe:
    """What running bwrap once showed.

    Attributes
    ----------
    path : str or None
        bwrap as found on PATH; None when it is not installed.
    works : bool
        The probe ran ``true`` in a sandbox with the runner's options.
    stderr : str
        The probe's own error output (its last 2000 characters).
    """
    path: str | None
    works: bool
    stderr: str = ""


def limits_only_requested() -> bool:
    """Did the TA ask for grading with resource limits only (KIN_SANDBOX=limits-only)?"""
    return os.environ.get(VARIABLE, "") == LIMITS_ONLY


def probe() -> Probe:
    """Run bwrap with the options the runner needs; a Probe of what happened."""
    path = shutil.which("bwrap")
    if path is None:
        return Probe(None, False, "")
    try:
        done = subprocess.run([path, *PROBE], capture_output=True, timeout=20)
    except (OSError, subprocess.TimeoutExpired) as error:
        return Probe(path, False, f"{type(error).__name__}: {error}")
    stderr = done.stderr.decode(errors="replace").strip()[-2000:]
    if done.returncode != 0 and not stderr:
        stderr = f"(no error output; exit status {done.returncode})"
    return Probe(path, done.returncode == 0, stderr)


def _read(path: str) -> str | None:
    try:
        return Path(path).read_text().strip()
    except OSError:
        return None


def in_container() -> bool:
    """Best guess: are we inside Docker, Podman or a Kubernetes pod?"""
    if Path("/.dockerenv").exists() or Path("/run/.containerenv").exists():
        return True
    cgroup = _read("/proc/1/cgroup") or ""
    return any(word in cgroup for word in ("docker", "kubepods", "containerd", "libpod", "lxc"))


def causes(root: bool | None = None) -> list[str]:
    """What on this machine keeps bwrap from making namespaces, and the fix of each."""
    root = os.geteuid() == 0 if root is None else root
    found = []
    if not root and _read("/proc/sys/kernel/apparmor_restrict_unprivileged_userns") == "1":
        found.append(
            "AppArmor restricts unprivileged user namespaces here "
            "(kernel.apparmor_restrict_unprivileged_userns = 1, Ubuntu 24.04's default). Allow them "
            "for bwrap alone with a profile, /etc/apparmor.d/bwrap:\n"
            "      abi <abi/4.0>,\n      include <tunables/global>\n"
            "      profile bwrap /usr/bin/bwrap flags=(unconfined) {\n        userns,\n"
            "        include if exists <local/bwrap>\n      }\n"
            "    then `sudo apparmor_parser -r /etc/apparmor.d/bwrap`; or, for the whole machine, "
            "`sudo sysctl -w kernel.apparmor_restrict_unprivileged_userns=0`; or grade as root")
    if not root and _read("/proc/sys/kernel/unprivileged_userns_clone") == "0":
        found.append("unprivileged user namespaces are off (kernel.unprivileged_userns_clone = 0): "
                     "`sudo sysctl -w kernel.unprivileged_userns_clone=1`, or grade as root")
    if _read("/proc/sys/user/max_user_namespaces") == "0":
        found.append("user namespaces are off (user.max_user_namespaces = 0): "
                     "`sudo sysctl -w user.max_user_namespaces=10000`")
    if in_container():
        found.append(
            "this is a container, and its runtime refuses the namespaces and mounts bwrap makes "
            "(Docker's default seccomp and AppArmor profiles, no CAP_SYS_ADMIN). Start the "
            "container with `--security-opt seccomp=unconfined --security-opt apparmor=unconfined` "
            "(and, for a grader that is root in it, `--cap-add SYS_ADMIN`), or grade with "
            "limits only. On Gradescope, whose containers you cannot start yourself: build the "
            "zip with `python -m autograder.distribute.gradescope.build --unsandboxed` "
            "(README, \"Gradescope\")")
    return found


def explain(found: Probe | None) -> str:
    """The message of a refusal: what is wrong, the probe's error, the fix, the opt-in."""
    if found is None or found.path is None:
        return ("no sandbox: bubblewrap (bwrap) is not installed, so student code cannot be "
                "confined. Install it: `sudo apt-get install bubblewrap` (Debian, Ubuntu) or "
                "`sudo dnf install bubblewrap` (Fedora, RHEL). " + OPT_IN)
    lines = [f"no sandbox: bubblewrap ({found.path}) is installed but could not make its "
             f"sandbox here. Its error:", "    " + found.stderr.replace("\n", "\n    ")]
    why = causes()
    if why:
        lines += ["Likely cause:" if len(why) == 1 else "Likely causes:"]
        lines += [f"  - {cause}" for cause in why]
    else:
        lines.append("bwrap needs new user namespaces (or, run as root, mount namespaces); "
                     "something on this machine refuses them (a sysctl, a security module, a "
                     "container): see the error above.")
    lines.append(OPT_IN)
    return "\n".join(lines)


def _path_in(line: str, marker: str) -> str:
    """The path a "...: PATH: <marker>" (bwrap, confine) or "<marker>: 'PATH'" (Python) line names."""
    before, _, after = line.partition(marker)
    if after.startswith(": "):
        return after[2:].strip("'\"")
    path = before.rstrip(": ").rsplit(": ", 1)[-1]
    return path.removeprefix("execvp ")


def cause_of(stderr: str) -> str | None:
    """The likely cause, in one line, of a child that died before it answered, from
    its stderr (bwrap's, grader_child.confine's or Python's last words); None if unclear."""
    lines = [line.strip() for line in stderr.splitlines() if line.strip()]
    for line in reversed(lines):
        if "Permission denied" in line:
            return (f"permission denied: {_path_in(line, 'Permission denied')} (a child that runs "
                    "as a uid of its own needs every folder above it open to other users, o+x, "
                    "and the file readable, o+r)")
        if "No such file or directory" in line:
            return f"not found in the sandbox: {_path_in(line, 'No such file or directory')}"
        if line.startswith("ModuleNotFoundError:"):
            return f"the Python in the sandbox cannot import a module: {line}"
    return lines[-1][:300] if lines else None
