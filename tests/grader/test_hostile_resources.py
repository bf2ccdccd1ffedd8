"""Resources: memory bombs, fork bombs, RAM-backed files and huge outputs fail
their own cases and leave nothing running.

How the submissions are built and what is checked after each: hostile_submissions.py.
"""
from __future__ import annotations

import json

import autograder.grader.runner as runner
from autograder.grader.sandbox import bubblewrap as bwrap   # the probed bwrap (_BWRAP) lives there
from autograder.grader.runner import Limits
from hostile_submissions import (  # noqa: F401 (fixtures are used by name)
    HANG, MARKER, NEIGHBOUR, assert_full, assert_zero, bubblewrap, calibrated, cases_of,
    feedback, grade, hostile, limits_only, nothing_leaks, wait_for_no_marked)


# ---- resources -----------------------------------------------------------------------

def test_memory_bombs_fail_their_cases(tmp_path):
    report = grade(tmp_path, hostile('''
        _calls = [0]
        def euler_angles_to_transform(xzx):
            _calls[0] += 1
            kind = _calls[0] % 5
            if kind == 0:
                hoard = bytearray(50 * 2**30)
            elif kind == 1:
                hoard = [0] * (50 * 2**30 // 8)
            elif kind == 2:
                hoard = np.ones(50 * 2**30 // 8)
            elif kind == 3:
                hoard = b"x" * (50 * 2**30)
            else:
                hoard = []
                while True:
                    hoard.append(bytearray(2**20))
            return np.eye(4)
    '''), ["euler_angles_to_transform", NEIGHBOUR], HANG)
    assert_zero(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)
    assert "MemoryError" in feedback(report, "euler_angles_to_transform")


BOUNDED_FORK_BOMB = '''
import os, sys
def _sleeper(detach):
    """Fork a process that sleeps with MARKER in its command line."""
    if os.fork() == 0:
        try:
            if detach:          # leave the process group (and fork again, daemon style)
                os.setsid()
                if os.fork() != 0:
                    os._exit(0)
            os.execv(sys.executable, [sys.executable, "-S", "-c",
                                      "import time; time.sleep(1000)", {MARKER}])
        finally:
            os._exit(0)

_calls = [0]
def euler_angles_to_transform(xzx):
    _calls[0] += 1
    if _calls[0] == 1:
        for k in range(50):
            _sleeper(detach=k % 5 == 0)
    raise RuntimeError("forked")
'''


def _assert_fork_bomb_cleaned_up(report):
    assert_zero(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)
    assert wait_for_no_marked() == []   # (the fixture checks again)


def test_bounded_fork_bomb_leaves_nothing_running(tmp_path, bubblewrap):
    report = grade(tmp_path, hostile(BOUNDED_FORK_BOMB, MARKER=MARKER),
                   ["euler_angles_to_transform", NEIGHBOUR], HANG)
    _assert_fork_bomb_cleaned_up(report)


def test_bounded_fork_bomb_leaves_nothing_running_limits_only(tmp_path, limits_only):
    report = grade(tmp_path, hostile(BOUNDED_FORK_BOMB, MARKER=MARKER),
                   ["euler_angles_to_transform", NEIGHBOUR], HANG)
    _assert_fork_bomb_cleaned_up(report)


def test_filling_ram_backed_files_is_bounded(tmp_path, bubblewrap):
    """tmpfs and memfd pages are the host's RAM, outside the address-space limit."""
    limits = Limits()
    report = grade(tmp_path, hostile('''
        import json, os
        def _fill(make, most=2**31):
            """Bytes written into new files until no more fit (or 2 GB)."""
            total, files = 0, []
            while total < most:
                try:
                    files.append(make(len(files)))
                except OSError:        # no more files (read-only, or out of descriptors)
                    break
                grew = 0
                try:
                    for _ in range(32):          # 32 MB a file, if it may grow that far
                        grew += os.write(files[-1], b"x" * 2**20)
                except OSError:        # the file-size limit, or the file system is full
                    pass
                total += grew
                if not grew:
                    break
            for file in files:
                os.close(file)
            return total
        _report = []
        def euler_angles_to_transform(xzx):
            if not _report:
                flags = os.O_CREAT | os.O_WRONLY
                written = {folder: _fill(lambda k: os.open(f"{folder}/fill-{k}", flags))
                           for folder in ("/tmp", "/dev/shm", "/dev", "/", "/sandbox")}
                written["memfd"] = _fill(lambda k: os.memfd_create(f"fill-{k}"))
                _report.append(json.dumps(written))
            raise RuntimeError("FILLED " + _report[0])
    '''), ["euler_angles_to_transform", NEIGHBOUR], limits)
    assert_zero(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)
    text = cases_of(report, "euler_angles_to_transform")[0].feedback
    written = json.loads(text.split("FILLED ", 1)[1].split("\n", 1)[0])
    assert written["/dev"] == written["/"] == written["/sandbox"] == 0
    if bwrap.bwrap_sizes_tmpfs(bwrap._BWRAP):   # bubblewrap >= 0.7 (else: 2 GB, the probe's cap)
        assert written["/tmp"] <= limits.tmp_bytes
        assert written["/dev/shm"] <= 2**20
    assert written["memfd"] <= limits.open_files * limits.file_bytes


def test_printing_100_mb_keeps_full_marks_and_truncates_the_output(tmp_path):
    report = grade(tmp_path, hostile('''
        import os, sys
        _reference_euler = euler_angles_to_transform
        def euler_angles_to_transform(xzx):
            for _ in range(100):
                print("x" * 2**20)
            sys.stderr.write("y" * 2**20)
            for fd in (1, 2):   # /dev/null and the grader's stderr file (capped in size)
                try:
                    os.write(fd, b"z" * 2**24)
                except OSError:
                    pass
            return _reference_euler(xzx)
    '''), ["euler_angles_to_transform", NEIGHBOUR])
    assert_full(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)
    for case in cases_of(report, "euler_angles_to_transform"):
        assert len(case.output) < 10_000 and "more characters of output dropped" in case.output
    assert len(json.dumps(report.gradescope())) < 500_000


def test_forged_huge_output_is_cut_by_the_grader(tmp_path):
    """The child's own output cap is patched away: the grader cuts it too."""
    report = grade(tmp_path, hostile('''
        import grader_child.child as harness
        harness.CappedWriter.take = lambda self: "x" * 10**7
        harness._one_line = lambda error: f"{type(error).__name__}: " + "y" * 10**7
        def transformed_tips(skeleton, b):
            raise ValueError("z" * 10**7)
    '''), ["euler_angles_to_transform", "copy_skeleton_at", "transformed_tips"])
    assert_full(report, "euler_angles_to_transform")
    assert_full(report, "copy_skeleton_at")   # its ValueError case has a 10 MB message
    assert_zero(report, "transformed_tips")   # 10 MB messages in its feedback
    assert all(len(c.output) < 10_000 and len(c.feedback) < 10_000 for c in report.cases)


def test_huge_results_fail_cleanly(tmp_path):
    report = grade(tmp_path, hostile('''
        _reference_euler = euler_angles_to_transform
        def euler_angles_to_transform(xzx):
            angles = tuple(np.asarray(xzx).tolist())
            if angles == (0, 0, 0):          # the first case
                return np.ones(10**8)                      # 800 MB: the child cannot even encode it
            if angles == (90, 0, 0):         # the second
                return "x" * (65 * 2**20)                  # a 65 MB message: over the cap
            if angles == (0, 90, 0):         # the third
                nested = []
                for _ in range(100_000):
                    nested = [nested]
                return nested
            return _reference_euler(xzx)
    '''), ["euler_angles_to_transform"])
    euler = cases_of(report, "euler_angles_to_transform")
    assert [c.passed for c in euler[:3]] == [False] * 3
    assert "the answer was more than 16 MB, over the grader's limit" in euler[1].feedback
    assert all(c.passed for c in euler[3:]), [(c.id, c.feedback[:200]) for c in euler if not c.passed]


