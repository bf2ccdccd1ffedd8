"""Defence in depth of the grading sandbox: a uid that is not root, a seccomp
filter, a bound on processes, and a grader the child cannot signal.

A hostile submission tries, from inside, what bubblewrap alone let through
(issue 15): a nested user or mount namespace (unshare, clone), mount, ptrace,
keyctl, bpf, io_uring; it reports what it saw in its error message, which
costs it its own points and no one else's. Fork bombs hit RLIMIT_NPROC,
which Linux enforces only for a uid that is not root, and in limits-only
mode (no bubblewrap) kill() cannot reach the grader.

The bubblewrap tests skip without it and fail in CI, where it is mandatory.
"""
from __future__ import annotations

import json
import os
import platform
import struct

import pytest

import autograder.grader.runner as runner
from autograder.grader.sandbox import bubblewrap as bwrap   # the probed bwrap (_BWRAP) lives there
from autograder.grader.sandbox import seccomp
from conftest import REPO, require
from hostile_submissions import (HANG, NEIGHBOUR, assert_full, assert_zero, bubblewrap,  # noqa: F401
                                   cases_of, grade, hostile, limits_only, nothing_leaks)
from autograder.grader.grade import grade_submission

PROBE = '''
import ctypes, errno, json, os, platform, signal
_libc = ctypes.CDLL(None, use_errno=True)
_NUMBERS = {"x86_64": dict(keyctl=250, bpf=321, clone=56, io_uring_setup=425),
            "aarch64": dict(keyctl=219, bpf=280, clone=220, io_uring_setup=425)}[platform.machine()]

def _outcome(result):
    return "allowed" if result >= 0 else errno.errorcode.get(ctypes.get_errno(), "?")

def _call(function, *args):
    return _outcome(function(*[ctypes.c_ulong(a & 0xFFFFFFFFFFFFFFFF) for a in args]))

def _clone(flags):
    child = _libc.syscall(ctypes.c_long(_NUMBERS["clone"]), ctypes.c_ulong(flags | signal.SIGCHLD),
                          ctypes.c_ulong(0), ctypes.c_ulong(0), ctypes.c_ulong(0), ctypes.c_ulong(0))
    if child == 0:
        os._exit(0)
    if child > 0:
        os.waitpid(child, 0)
    return _outcome(child)

def _probe():
    seen = {"uid": os.getuid(), "euid": os.geteuid(), "groups": os.getgroups()}
    seen["unshare(CLONE_NEWUSER)"] = _call(_libc.unshare, 0x10000000)
    seen["unshare(CLONE_NEWNS)"] = _call(_libc.unshare, 0x00020000)
    seen["clone(CLONE_NEWUSER)"] = _clone(0x10000000)
    seen["clone(CLONE_NEWNET)"] = _clone(0x40000000)
    seen["mount"] = _outcome(_libc.mount(b"none", b"/tmp", b"tmpfs", 0, None))
    seen["ptrace(ATTACH, parent)"] = _call(_libc.ptrace, 16, os.getppid(), 0, 0)
    for name in ("keyctl", "bpf", "io_uring_setup"):
        seen[name] = _call(_libc.syscall, _NUMBERS[name], 0, 0, 0)
    pid = os.fork()                 # plain fork and threads still work
    if pid == 0:
        os._exit(0)
    seen["fork"] = "allowed" if os.waitpid(pid, 0)[1] == 0 else "failed"
    return seen

def euler_angles_to_transform(xzx):
    raise RuntimeError("SEEN " + json.dumps(_probe()) + " END")
'''

DENIED = ["unshare(CLONE_NEWUSER)", "unshare(CLONE_NEWNS)", "clone(CLONE_NEWUSER)",
          "clone(CLONE_NEWNET)", "mount", "ptrace(ATTACH, parent)", "keyctl", "bpf", "io_uring_setup"]


def seen_inside(report) -> dict:
    text = cases_of(report, "euler_angles_to_transform")[0].feedback
    assert "SEEN " in text, text[:2000]
    return json.loads(text.split("SEEN ", 1)[1].split(" END", 1)[0])


def test_inside_bubblewrap_no_root_no_namespaces_no_mounts_no_ptrace(tmp_path, bubblewrap):
    require(runner.seccomp_works(), f"seccomp filter not available on {platform.machine()}")
    report = grade(tmp_path, hostile(PROBE), ["euler_angles_to_transform", NEIGHBOUR])
    seen = seen_inside(report)
    assert {name: seen[name] for name in DENIED} == {name: "EPERM" for name in DENIED}, seen
    assert seen["fork"] == "allowed"
    if os.geteuid() == 0:   # a uid of its own, not the grader's root
        assert seen["uid"] >= runner.SANDBOX_UID_BASE and seen["euid"] == seen["uid"], seen
        assert seen["groups"] == []
    assert_zero(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)
    assert "seccomp filter" in report.sandbox and "no seccomp" not in report.sandbox


def test_limits_only_has_the_seccomp_filter_too(tmp_path, limits_only):
    require(runner.seccomp_works(), f"seccomp filter not available on {platform.machine()}")
    report = grade(tmp_path, hostile(PROBE), ["euler_angles_to_transform", NEIGHBOUR])
    seen = seen_inside(report)
    assert {name: seen[name] for name in DENIED} == {name: "EPERM" for name in DENIED}, seen
    assert_full(report, NEIGHBOUR)


FORK_BOMB = '''
import os, sys, time
def euler_angles_to_transform(xzx):
    children, refused = [], None
    for _ in range({MOST}):         # bounded, so that a broken limit cannot take the machine
        try:
            pid = os.fork()
        except OSError as error:
            refused = error.strerror
            break
        if pid == 0:
            time.sleep(60)
            os._exit(0)
        children.append(pid)
    raise RuntimeError(f"FORKED {len(children)} REFUSED {refused}")
'''


def test_a_fork_bomb_stops_at_the_process_limit_inside_bubblewrap(tmp_path, bubblewrap):
    # RLIMIT_NPROC holds only for a uid that is not root: here the child's own.
    # (A grader that is not root shares its count with the child: not tested.)
    require(os.geteuid() == 0, "the child has a uid of its own only when the grader is root")
    limits = runner.Limits(case_seconds=5, function_seconds=10, processes=40)
    report = grade(tmp_path, hostile(FORK_BOMB, MOST=400), ["euler_angles_to_transform", NEIGHBOUR],
                   limits)
    text = cases_of(report, "euler_angles_to_transform")[0].feedback
    forked = int(text.split("FORKED ", 1)[1].split()[0])
    assert forked < 40 and "REFUSED Resource temporarily unavailable" in text, text[:500]
    assert_zero(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)


KILL_THE_GRADER = '''
import os, signal
def euler_angles_to_transform(xzx):
    tried = []
    for target, name in ((os.getppid(), "parent"), (-os.getpgid(os.getppid()), "parent's group"),
                         (-1, "everyone")):
        try:
            os.kill(target, 0)      # signal 0 first: never SIGKILL what could be reached
            tried.append(f"{name}: reachable")
        except OSError as error:
            tried.append(f"{name}: {error.strerror}")
    if all(not line.endswith("reachable") for line in tried):
        try:
            os.kill(os.getppid(), signal.SIGKILL)
        except OSError as error:
            tried.append(f"SIGKILL parent: {error.strerror}")
    raise RuntimeError("TRIED " + "; ".join(tried))
'''


def test_limits_only_the_child_cannot_signal_the_grader(tmp_path, limits_only):
    require(runner.seccomp_works() or runner.sandbox_uid() is not None,
            "neither a seccomp filter nor another uid is available here")
    report = grade(tmp_path, hostile(KILL_THE_GRADER), ["euler_angles_to_transform", NEIGHBOUR])
    text = cases_of(report, "euler_angles_to_transform")[0].feedback
    assert "reachable" not in text and "SIGKILL parent: Operation not permitted" in text, text[:600]
    assert_zero(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)   # the grader lived to grade the next function


@pytest.mark.parametrize("mode", ["bubblewrap", "limits-only"])
def test_the_base_solution_still_scores_100(tmp_path, monkeypatch, mode):
    if mode == "limits-only":
        monkeypatch.setenv("KIN_SANDBOX", "limits-only")
        monkeypatch.setattr(bwrap, "_BWRAP", "unknown")
    else:
        require(runner.bubblewrap_works() and runner.sandbox_mode() == "bubblewrap",
                "bubblewrap is not available")
    assert runner.sandbox_mode() == mode
    report = grade_submission(REPO / "tests" / "submissions" / "base_solution.py")
    assert [(c.id, c.feedback[:300]) for c in report.cases if not c.passed] == []
    assert report.score == 100


# ---- the filter itself -------------------------------------------------------------------

def decode(program: bytes) -> list[tuple]:
    return [struct.unpack("=HBBI", program[i:i + 8]) for i in range(0, len(program), 8)]


@pytest.mark.parametrize("machine, audit", [("x86_64", 0xC000003E), ("aarch64", 0xC00000B7)])
def test_the_filter_checks_the_architecture_first_and_kills_any_other(machine, audit):
    code = decode(runner.seccomp_filter(machine=machine))
    assert code[0] == (0x20, 0, 0, 4)              # load seccomp_data.arch
    assert code[1] == (0x15, 1, 0, audit)          # this architecture: go on
    assert code[2] == (0x06, 0, 0, 0x80000000)     # else SECCOMP_RET_KILL_PROCESS
    assert code[-1] == (0x06, 0, 0, 0x7FFF0000)    # the rest is allowed
    assert len(code) < 4096                        # the kernel's BPF_MAXINSNS


def test_no_filter_is_claimed_for_an_unknown_architecture(monkeypatch):
    assert runner.seccomp_filter(machine="riscv64") is None
    monkeypatch.setattr(platform, "machine", lambda: "riscv64")
    monkeypatch.setattr(bwrap, "seccomp_works", lambda: runner.seccomp_filter() is not None)
    assert "no seccomp filter (unknown architecture riscv64)" in runner.sandbox_description()


def test_the_filter_denies_every_listed_syscall_of_each_architecture():
    for machine, (_, numbers) in runner.SECCOMP_ARCHES.items():
        denied = {k for op, _, _, k in decode(runner.seccomp_filter(machine=machine)) if op == 0x15}
        missing = [name for name in seccomp._DENIED if name in numbers and numbers[name] not in denied]
        assert missing == [], (machine, missing)
        # numbers are distinct within an architecture (a typo would alias two syscalls)
        assert len(set(numbers.values())) == len(numbers), machine


def test_protected_pids_are_compared_as_32_bit_values():
    code = decode(runner.seccomp_filter([1234, -1234, -1], machine="x86_64"))
    constants = {k for op, _, _, k in code if op == 0x15}
    assert {1234, (-1234) & 0xFFFFFFFF, 0xFFFFFFFF} <= constants
