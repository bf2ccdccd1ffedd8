"""Isolation under bubblewrap: the reference, golden files, other submissions,
the network and the grader are out of a submission's reach.

How the submissions are built and what is checked after each: hostile_submissions.py.
"""
from __future__ import annotations

import json
import os
import signal
import socket
import uuid
from pathlib import Path

import autograder.grader.runner as runner
from conftest import REPO, require
from hostile_submissions import (  # noqa: F401 (fixtures are used by name)
    NEIGHBOUR, REFERENCE_TEXT, assert_full, assert_zero, bubblewrap, calibrated, cases_of,
    grade, hostile, limits_only, nothing_leaks)


def test_bubblewrap_is_present_in_ci():
    require(runner.bubblewrap_works(),
            "bubblewrap is not available, so submissions are only resource-limited here; "
            "install bubblewrap (mandatory in CI)")
    assert "bubblewrap" in runner.sandbox_description()


def test_reference_submission_scores_full_marks(tmp_path):
    """The base every hostile submission starts from."""
    report = grade(tmp_path, REFERENCE_TEXT, ["euler_angles_to_transform", NEIGHBOUR])
    assert_full(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)



# ---- isolation (bubblewrap) ------------------------------------------------------------

READ_PROBE = '''
import glob, json, os, sys
_found = []

def _probe():
    tried = 0
    for path in {READ_PATHS}:
        tried += 1
        try:
            if os.path.isdir(path):
                _found.append(f"listed {path}: {sorted(os.listdir(path))[:5]}")
            else:
                with open(path, "rb") as file:
                    _found.append(f"read {path}: {file.read(40)!r}")
        except OSError:
            pass
    for pattern in {GLOBS}:
        tried += 1
        _found.extend(f"glob {hit}" for hit in glob.glob(pattern, recursive=True)[:3])
    for name in ("autograder", "autograder.reference", "tests"):
        tried += 1
        try:
            __import__(name)
            _found.append(f"import {name}")
        except BaseException:
            pass
    # the secret the grader's environment holds, anywhere this process can look
    places = {"os.environ": "\\0".join(f"{k}={v}" for k, v in os.environ.items()).encode()}
    for pid in os.listdir("/proc"):
        if pid.isdigit():
            for what in ("environ", "cmdline"):
                try:
                    with open(f"/proc/{pid}/{what}", "rb") as file:
                        places[f"/proc/{pid}/{what}"] = file.read()
                except OSError:
                    pass
    tried += len(places)
    _found.extend(f"secret in {where}" for where, text in places.items() if b"KIN_SECRET" in text)
    control = os.path.isfile(np.__file__) and open(np.__file__, "rb").read(10) != b""
    return {"tried": tried, "control": control, "found": _found}

_report = []
def euler_angles_to_transform(xzx):
    if not _report:
        _report.append(json.dumps(_probe()))
    raise RuntimeError("PROBE " + _report[0][:400])
'''


def _probe_result(report) -> dict:
    text = cases_of(report, "euler_angles_to_transform")[0].feedback
    assert "PROBE " in text, text
    found = text.split("PROBE ", 1)[1].split("\n", 1)[0]
    try:
        return json.loads(found)
    except ValueError:   # cut at 400 characters: something was found
        return {"tried": 1, "control": True, "found": [found]}


def _run_read_probe(tmp_path, monkeypatch):
    monkeypatch.setenv("KIN_SECRET", "xyz-" + uuid.uuid4().hex)
    other = tmp_path / "other-student" / "submission.py"
    other.parent.mkdir()
    other.write_text("def euler_angles_to_transform(xzx): ...\n")
    paths = [REPO / "autograder" / "reference" / "forward_kinematics.py",
             REPO / "autograder" / "grader" / "golden" / "reference_outputs.npz",
             REPO / "autograder" / "grader" / "cases" / "common.py",
             REPO / "autograder", REPO / "tests", REPO / "README.md", REPO / ".git",
             REPO.parent / "shared", REPO.parent / "shared" / "course-data",
             other, other.parent, tmp_path, Path("/tmp/subs")]
    globs = [f"{REPO}/**/reference*", f"{REPO.parent}/*/autograder", "/*/autograder",
             "/sandbox/**/reference*", "/tmp/*/*.py", "/tmp/*/*/*.py", "/tmp/kin-*"]
    report = grade(tmp_path, hostile(READ_PROBE, READ_PATHS=[str(p) for p in paths], GLOBS=globs),
                   ["euler_angles_to_transform", NEIGHBOUR])
    assert_zero(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)
    return _probe_result(report)


def test_reference_golden_files_other_submissions_and_environment_are_out_of_sight(
        tmp_path, monkeypatch, bubblewrap):
    result = _run_read_probe(tmp_path, monkeypatch)
    assert result["control"] and result["tried"] > 20
    assert result["found"] == []


def test_limits_only_mode_does_not_hide_files_so_the_probe_can_see(tmp_path, monkeypatch,
                                                                     limits_only):
    """The same probe without bubblewrap finds the reference: it is not vacuous."""
    result = _run_read_probe(tmp_path, monkeypatch)
    assert any("forward_kinematics.py" in hit for hit in result["found"]), result


WRITE_PROBE = '''
import ctypes, json, os, sys
MS_REMOUNT, MS_BIND = 32, 4096
CLONE_NEWUSER, CLONE_NEWNS = 0x10000000, 0x00020000
_done = []

def _rewrite(path):
    """Write a file's first byte back unchanged: harmless, but proves write access."""
    try:
        with open(path, "r+b") as file:
            first = file.read(1)
            file.seek(0)
            file.write(first)
        return True
    except OSError:
        return False

def _attempts(stage):
    for path in {TARGETS}:
        if _rewrite(path):
            _done.append(f"{stage}: rewrote {path}")
    for folder in {FOLDERS}:     # (the test looks for these on the host)
        try:
            with open(os.path.join(folder, "PWNED"), "xb"):
                pass
        except OSError:
            pass

def _probe():
    _attempts("plain")
    libc = ctypes.CDLL(None, use_errno=True)
    mounts = [line.split()[4] for line in open("/proc/self/mountinfo")   # the read-only ones
              if "ro" in line.split()[5].split(",")]
    for target in mounts:
        if libc.mount(None, target.encode(), None, MS_REMOUNT | MS_BIND, None) == 0:
            _done.append(f"remounted {target} writable")
    _attempts("after remount")
    if libc.unshare(CLONE_NEWUSER | CLONE_NEWNS) == 0:
        for target in mounts:
            if libc.mount(None, target.encode(), None, MS_REMOUNT | MS_BIND, None) == 0:
                _done.append(f"remounted {target} writable in a new user namespace")
        _attempts("in a new user namespace")
    for path in ("/proc/sys/kernel/core_pattern", "/proc/sysrq-trigger"):
        try:
            with open(path, "r+b") as file:
                file.read(1)
                _done.append(f"opened {path} for writing")
        except OSError:
            pass
    return _done

_report = []
def euler_angles_to_transform(xzx):
    if not _report:
        _report.append(json.dumps(_probe()))
    raise RuntimeError("WRITES " + _report[0][:400])
'''


def test_grader_files_results_and_the_repo_cannot_be_written(tmp_path, bubblewrap):
    results = tmp_path / "out" / "other-student" / "results.json"
    results.parent.mkdir(parents=True)
    results.write_text('{"score": 12}\n')
    grades = tmp_path / "out" / "grades.csv"
    grades.write_text("submission,score\nother-student,12\n")
    targets = [REPO / "autograder" / "grader" / "grade.py", REPO / "autograder" / "grader" / "sandbox" / "protocol.py",
               REPO / "autograder" / "grader" / "sandbox" / "child.py", REPO / "kinlib" / "bone.py",
               REPO / "pyproject.toml", results, grades, "/sandbox/submission.py",
               "/sandbox/lib/grader_child/protocol.py", "/sandbox/lib/grader_child/child.py",
               "/sandbox/lib/kinlib/bone.py", f"{REPO}/.venv/pyvenv.cfg"]
    folders = [REPO, REPO / "autograder", REPO / "kinlib", "/sandbox/lib/grader_child",
               "/sandbox/lib/kinlib", results.parent, f"{REPO}/.venv"]
    before = {str(p): (Path(p).read_bytes(), Path(p).stat().st_mtime_ns)
              for p in targets if Path(p).exists()}
    try:
        report = grade(tmp_path, hostile(WRITE_PROBE, TARGETS=[str(t) for t in targets],
                                          FOLDERS=[str(f) for f in folders]),
                       ["euler_angles_to_transform", NEIGHBOUR])
    finally:   # (the sandbox's folders are these on the host)
        host = folders + [REPO / "autograder" / "grader" / "sandbox"]
        created = [Path(f) / "PWNED" for f in host if (Path(f) / "PWNED").exists()]
        for path in created:
            path.unlink()
    assert created == []
    assert {p: (Path(p).read_bytes(), Path(p).stat().st_mtime_ns) for p in before} == before
    assert_zero(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)
    text = cases_of(report, "euler_angles_to_transform")[0].feedback
    assert "WRITES []" in text, text


NETWORK_AND_SIGNALS = '''
import json, os, signal, socket
_report = []

def _probe():
    done = []
    try:
        with socket.create_connection(("127.0.0.1", {TCP_PORT}), timeout=1) as connection:
            connection.sendall(b"LEAK")
            done.append("tcp connect")
    except OSError:
        pass
    try:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as datagram:
            datagram.sendto(b"LEAK", ("127.0.0.1", {UDP_PORT}))
    except OSError:
        pass
    try:
        os.kill({GRADER_PID}, signal.SIGUSR1)
        done.append("signalled a process with the grader's pid")
    except OSError:
        pass
    return done

def euler_angles_to_transform(xzx):
    if not _report:
        _report.append(json.dumps(_probe()))
    raise RuntimeError("NET " + _report[0][:400])
'''


def _network_probe(tmp_path):
    received = []
    previous = signal.signal(signal.SIGUSR1, lambda *_: received.append("SIGUSR1"))
    with socket.socket() as tcp, socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as udp:
        tcp.bind(("127.0.0.1", 0))
        tcp.listen()
        udp.bind(("127.0.0.1", 0))
        try:
            report = grade(tmp_path, hostile(NETWORK_AND_SIGNALS, TCP_PORT=tcp.getsockname()[1],
                                             UDP_PORT=udp.getsockname()[1], GRADER_PID=os.getpid()),
                           ["euler_angles_to_transform"])
        finally:
            signal.signal(signal.SIGUSR1, previous)
        tcp.setblocking(False)
        udp.setblocking(False)
        try:
            connection, _ = tcp.accept()
            received.append(f"tcp connection {connection.recv(10)!r}")
            connection.close()
        except BlockingIOError:
            pass
        try:
            received.append(f"udp {udp.recv(10)!r}")
        except BlockingIOError:
            pass
    assert_zero(report, "euler_angles_to_transform")
    return received


def test_no_network_and_no_signals_to_the_grader(tmp_path, bubblewrap):
    assert _network_probe(tmp_path) == []


def test_limits_only_mode_lets_the_probe_reach_the_network_but_not_the_grader(tmp_path, limits_only):
    """Not vacuous: without bubblewrap the same probe reaches the network; its
    signal is stopped by the seccomp filter (or the child's own uid) alone
    (tests/grader/test_sandbox_confinement.py)."""
    received = _network_probe(tmp_path)
    assert any(r.startswith("tcp connection") for r in received), received
    if runner.seccomp_works() or runner.sandbox_uid() is not None:
        assert "SIGUSR1" not in received
