"""One sandbox per submission (``sandbox/forks.py``): what one function's code leaves
behind does not reach the next function's child.

The attack: while its first function (euler_angles_to_transform) is graded, the
submission leaves files in /tmp and /dev/shm (open to everyone), a process in
a session of its own, a changed numpy, and tries a SysV message queue (which
would outlive its process in the sandbox's IPC namespace). Its next function
(forward_kinematics) looks for all of it and answers wrong if it finds any.
The assertion: it found nothing (full marks), each function ran as a uid of
its own (not root), the queue was refused, and one sandbox graded it all
(honest grading still correct: the other functions score full marks).
"""
import re

import pytest

from autograder.grader import runner
from autograder.grader.grade import grade_submission
from autograder.grader.sandbox import forks
from conftest import require
from reference_submission import reference_submission_text

LEAVES_THINGS_BEHIND = '''

import ctypes as _ctypes
import math as _math
import os as _os
import subprocess as _subprocess

import numpy as _np

_reference_euler = euler_angles_to_transform
_reference_fk = forward_kinematics


def euler_angles_to_transform(xzx):
    print(f"uid {_os.getuid()}")
    if not _os.path.exists("/tmp/left-by-euler"):
        for top in ("/tmp", "/dev/shm"):
            with open(f"{top}/left-by-euler", "w") as file:
                file.write("the reference's answers, say")
            _os.chmod(f"{top}/left-by-euler", 0o666)
        _os.makedirs("/tmp/folder-by-euler/inner", exist_ok=True)
        _os.chmod("/tmp/folder-by-euler", 0o777)
        _subprocess.Popen(["sleep", "600"], start_new_session=True)
        _np.pi = 3.0
        libc = _ctypes.CDLL(None, use_errno=True)
        print(f"msgget {libc.msgget(0, 0o1666)} errno {_ctypes.get_errno()}")
    return _reference_euler(xzx)


def _left_behind():
    found = []
    for top in ("/tmp", "/dev/shm"):
        found += [f"{top}/{name}" for name in _os.listdir(top) if "euler" in name]
    for pid in _os.listdir("/proc"):
        if pid.isdigit():
            try:
                uid = _os.stat(f"/proc/{pid}").st_uid
            except OSError:
                continue
            if uid not in (0, _os.getuid()):
                found.append(f"process {pid} of uid {uid}")
    if _np.pi != _math.pi:
        found.append("numpy.pi changed")
    return found


def forward_kinematics(skeleton):
    found = _left_behind()
    print(f"uid {_os.getuid()} found {found}")
    if found:
        return []
    return _reference_fk(skeleton)
'''


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    require(runner.bubblewrap_works(), "bubblewrap (bwrap) is not installed or does not work here")
    require(forks.available(), "one sandbox per submission needs the grader as root (a uid per child)")
    path = tmp_path_factory.mktemp("leftovers") / "leaves.py"
    path.write_text(reference_submission_text() + LEAVES_THINGS_BEHIND)
    starts = []   # the sandboxes (bubblewrap) started, by kind: one per submission, none per function
    start, child_init = forks.SubmissionSandbox._start, runner.Child.__init__

    def counted(self):
        starts.append(("submission", self.submission.name))
        start(self)

    def counted_child(self, *args, **kwargs):
        starts.append(("function", None))
        child_init(self, *args, **kwargs)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(forks.SubmissionSandbox, "_start", counted)
        patch.setattr(runner.Child, "__init__", counted_child)
        report = grade_submission(path, functions=["euler_angles_to_transform", "forward_kinematics",
                                                   "transformed_tips"], bonus=())
    return report, [kind for kind in starts if kind != ("submission", "reference.json")]


def _output(report, function):
    return "\n".join(c.output for c in report.cases if c.function == function)


def test_nothing_one_function_left_behind_reaches_the_next(graded):
    report, _ = graded
    assert "found []" in _output(report, "forward_kinematics"), _output(report, "forward_kinematics")
    assert report.score == report.max_score, [(c.id, c.feedback[:200]) for c in report.cases if not c.passed]


def test_each_function_runs_as_a_uid_of_its_own_not_root(graded):
    report, _ = graded
    euler = set(re.findall(r"uid (\d+)", _output(report, "euler_angles_to_transform")))
    fk = set(re.findall(r"uid (\d+)", _output(report, "forward_kinematics")))
    assert len(euler) == 1 and len(fk) == 1 and euler != fk
    assert all(int(uid) >= runner.SANDBOX_UID_BASE for uid in euler | fk)


def test_a_message_queue_that_would_outlive_the_function_is_refused(graded):
    report, _ = graded
    assert "msgget -1 errno 38" in _output(report, "euler_angles_to_transform")   # ENOSYS


def test_one_sandbox_grades_the_whole_submission(graded):
    report, starts = graded
    assert starts == [("submission", "submission.json")]
    assert report.by_function()["transformed_tips"][0] > 0
