"""Memory held outside the address-space limit, by one process or twenty (issue 24, D7).

RLIMIT_AS bounds each process's address space, not the pages of a memfd
(memfd_create, then write): one process held 640 MB beyond its limit, and
the process limit multiplied it. Where the grader can make cgroups, all of a
child's processes share one memory cgroup (autograder/grader/sandbox/
memory_cgroup.py): the kernel kills the submission at the limit, and the
case fails with "used more than N MB in all its processes together". Where
it cannot (forced here with KIN_MEMORY_CGROUP=off), the seccomp filter
refuses memfd_create instead.

Each attack: the hostile function fails with the clear message or the
refusal, its neighbour in the same submission keeps full marks, and no
cgroup of this grader is left afterwards (``no_cgroup_left``, for every
test here; the leak checks of test_hostile_* apply too). The attacks
run with a small address space (512 MB, so a 608 MB cgroup limit) to stay
cheap: what they try to hold is well over it either way. The cgroup tests
need a grader that can make cgroups (root here; mandatory in CI, which
runs as root); the fallback's need the seccomp filter.
"""
from __future__ import annotations

import dataclasses
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

import pytest

import autograder.grader.runner as runner
from autograder.grader.sandbox import bubblewrap as bwrap   # the probed bwrap (_BWRAP) lives there
from autograder.grader import sandbox_check
from autograder.grader.cases import DEFAULT_SEED, cases_for
from autograder.grader.sandbox import memory_cgroup
from conftest import REPO, require
from hostile_submissions import (HANG, NEIGHBOUR, QUICK_HANG, assert_full,  # noqa: F401
                                   assert_zero, bubblewrap, cases_of, feedback, grade, hostile,
                                   limits_only, nothing_leaks)
from test_sandbox_confinement import decode

SMALL = dataclasses.replace(HANG, memory_bytes=512 * 2**20)   # cgroup limit: 512 + 64 + 32 = 608 MB
OUT_OF_MEMORY = f"used more than {SMALL.submission_memory_bytes // 2**20} MB in all its processes together"
FUNCTION = "euler_angles_to_transform"

# Each attack runs in the function's first case only (the kernel takes a second or
# more to find a cgroup out of memory; a child is started again after each case it lost).
FIRST_CASE = cases_for(FUNCTION, DEFAULT_SEED)[0].id

# 60 memfds of 16 MB each (RLIMIT_FSIZE): 960 MB, none of it in the address space.
ONE_PROCESS = '''
import os
def euler_angles_to_transform(xzx):
    if _harness("case")["id"] != {FIRST_CASE}:
        raise RuntimeError("not the attacked case")
    held = []
    try:
        while len(held) < 60:
            fd = os.memfd_create("hoard")
            for _ in range(16):
                os.write(fd, b"x" * 2**20)
            held.append(fd)
    except OSError as error:
        raise RuntimeError(f"REFUSED after {len(held)} memfds: {error.strerror}")
    raise RuntimeError(f"HELD {len(held)} memfds")
'''

# 20 processes, each with 7 memfds of 16 MB: 2.2 GB; they hold it until the case ends.
TWENTY_PROCESSES = '''
import os, time
def euler_angles_to_transform(xzx):
    if _harness("case")["id"] != {FIRST_CASE}:
        raise RuntimeError("not the attacked case")
    ready_r, ready_w = os.pipe()
    for _ in range(20):
        if os.fork() == 0:
            try:
                for _ in range(7):
                    fd = os.memfd_create("hoard")
                    for _ in range(16):
                        os.write(fd, b"x" * 2**20)
                os.write(ready_w, b"+")
            except OSError:
                os.write(ready_w, b"-")
            time.sleep(60)
            os._exit(0)
    answers = b""
    while len(answers) < 20:
        answers += os.read(ready_r, 20)
    raise RuntimeError(f"HELD {answers.count(b'+')} of 20")
'''


def attacked_case(report) -> str:
    """The feedback of the case the attack ran in."""
    return next(c.feedback for c in cases_of(report, FUNCTION) if c.id == FIRST_CASE)


def leftover_cgroups() -> list[str]:
    """Cgroups this grader made that are still there (none may outlive its child)."""
    found = memory_cgroup.find_place()[0]
    if found is None or found.memory is None:
        return []
    folders = {found.memory, found.pids} - {None}
    return sorted(str(path) for folder in folders
                  for path in folder.glob(f"{memory_cgroup.PREFIX}{os.getpid()}-*"))


@pytest.fixture(autouse=True)
def no_cgroup_left():
    before = leftover_cgroups()
    yield
    assert leftover_cgroups() == before


def _cgroups_here():
    # Not one of the CI-mandatory resources: where the grader cannot make a cgroup
    # (a container with /sys/fs/cgroup read-only), the fallback applies, and the
    # tests of the fallback (no_cgroup) are the ones that must pass.
    if memory_cgroup.place() is None:
        pytest.skip(f"the grader cannot make memory cgroups here ({memory_cgroup.why_not()}); "
                    "the fallback (memfd_create refused) is tested instead")


@pytest.fixture
def cgroup():
    _cgroups_here()


@pytest.fixture
def no_cgroup(monkeypatch):
    """The fallback, forced: no cgroup, memfd_create refused by the seccomp filter."""
    require(runner.seccomp_works(), f"seccomp filter not available on {platform.machine()}")
    monkeypatch.setenv(memory_cgroup.VARIABLE, "off")
    assert memory_cgroup.place() is None


@pytest.mark.parametrize("attack", [ONE_PROCESS, TWENTY_PROCESSES], ids=["one process", "20 processes"])
def test_memfds_past_the_cgroup_limit_end_the_case_with_the_clear_message(tmp_path, bubblewrap, cgroup,
                                                                         attack):
    report = grade(tmp_path, hostile(attack, FIRST_CASE=FIRST_CASE), [FUNCTION, NEIGHBOUR], SMALL)
    text = attacked_case(report)
    assert OUT_OF_MEMORY in text and "HELD" not in text, text[:600]
    assert_zero(report, FUNCTION)
    assert_full(report, NEIGHBOUR)
    assert report.problems == {} and report.not_graded == []   # the case's failure, not the grader's
    assert "memory: cgroup memory.max=" in report.sandbox


def test_memfds_past_the_limit_limits_only(tmp_path, limits_only, cgroup):
    """Without bubblewrap's pid namespace, the cgroup alone ends the 20 processes."""
    report = grade(tmp_path, hostile(TWENTY_PROCESSES, FIRST_CASE=FIRST_CASE), [FUNCTION, NEIGHBOUR], SMALL)
    assert OUT_OF_MEMORY in attacked_case(report)
    assert_zero(report, FUNCTION)
    assert_full(report, NEIGHBOUR)


@pytest.mark.parametrize("attack", [ONE_PROCESS, TWENTY_PROCESSES], ids=["one process", "20 processes"])
def test_without_a_cgroup_memfd_create_is_refused(tmp_path, bubblewrap, no_cgroup, attack):
    report = grade(tmp_path, hostile(attack, FIRST_CASE=FIRST_CASE), [FUNCTION, NEIGHBOUR], SMALL)
    text = attacked_case(report)
    assert "REFUSED after 0 memfds: Function not implemented" in text or "HELD 0 of 20" in text, text[:600]
    assert_zero(report, FUNCTION)
    assert_full(report, NEIGHBOUR)
    assert "memory: per-process limit, memfd_create refused" in report.sandbox


MULTIPROCESSING = '''
_reference_euler = euler_angles_to_transform
def euler_angles_to_transform(xzx):
    """The reference's answer, computed in a worker process (a Queue: a pipe and a semaphore)."""
    import multiprocessing
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    worker = context.Process(target=lambda: queue.put(_reference_euler(xzx)))
    worker.start()
    answer = queue.get(timeout=60)
    worker.join()
    return answer
'''


@pytest.mark.parametrize("memory", ["cgroup", "no cgroup"])
def test_honest_multiprocessing_scores_in_both(tmp_path, monkeypatch, memory):
    """numpy, kinlib and multiprocessing need neither memfd_create nor shmget."""
    if memory == "no cgroup":
        monkeypatch.setenv(memory_cgroup.VARIABLE, "off")
    else:
        _cgroups_here()
    report = grade(tmp_path, hostile(MULTIPROCESSING), [FUNCTION])
    assert_full(report, FUNCTION)


DETACHED_SLEEPERS = '''
import os, time
def euler_angles_to_transform(xzx):
    for _ in range(3):          # leave the process group and the child's tree, daemon style
        if os.fork() == 0:
            os.setsid()
            if os.fork() == 0:
                time.sleep(1000)
            os._exit(0)
    time.sleep(1000)
'''


@pytest.mark.parametrize("mode", ["bubblewrap", "limits-only"])
def test_no_cgroup_is_left_after_a_child_killed_on_timeout(tmp_path, monkeypatch, cgroup, mode):
    if mode == "limits-only":
        monkeypatch.setenv("KIN_SANDBOX", "limits-only")
        monkeypatch.setattr(bwrap, "_BWRAP", "unknown")
    else:
        require(runner.bubblewrap_works(), "bubblewrap is not available")
    made = []

    def recording(*args):
        made.append(memory_cgroup.SubmissionCgroup(memory_cgroup.place(), *args))
        return made[-1]

    monkeypatch.setattr(memory_cgroup, "create", recording)
    report = grade(tmp_path, hostile(DETACHED_SLEEPERS), [FUNCTION], QUICK_HANG)
    assert "waiting without computing" in feedback(report, FUNCTION)
    assert made and all(cgroup.folders == [] for cgroup in made)   # removed, with every sleeper in it
    assert leftover_cgroups() == []


def cgroups_of_dead_graders() -> set[str]:
    """Cgroups whose grader (the pid in their name) is gone: leaked."""
    found = memory_cgroup.find_place()[0]
    folders = {found.memory, found.pids} - {None}
    return {str(path) for folder in folders for path in folder.glob(memory_cgroup.PREFIX + "*")
            if not Path("/proc", path.name[len(memory_cgroup.PREFIX):].split("-")[0]).exists()}


def test_no_cgroup_is_left_after_a_batch_graded_by_two_workers(tmp_path, bubblewrap, cgroup):
    paths = []
    for name in ("first", "second"):
        paths.append(tmp_path / f"{name}.py")
        paths[-1].write_text("def euler_angles_to_transform(xzx):\n    raise RuntimeError('no')\n")
    before = cgroups_of_dead_graders()
    done = subprocess.run([sys.executable, "-m", "autograder", "grade", *map(str, paths), "--out",
                           str(tmp_path / "out"), "--workers", "2", "--quiet"],
                          cwd=REPO, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    for name in ("first", "second"):   # graded, each child in a cgroup
        results = json.loads((tmp_path / "out" / name / "results.json").read_text())
        assert "memory: cgroup memory.max=2144 MB" in json.dumps(results)
    assert cgroups_of_dead_graders() - before == set()


# ---- what the grader says, and the filter ----------------------------------------------------

def test_the_limit_is_the_address_space_plus_tmp_plus_slack():
    limits = runner.Limits()
    assert limits.submission_memory_bytes == limits.memory_bytes + limits.tmp_bytes + 32 * 2**20
    assert limits.submission_memory_bytes // 2**20 == 2144


def test_the_description_and_the_sandbox_check_say_which_bound_applies(monkeypatch, capsys):
    require(runner.seccomp_works(), f"seccomp filter not available on {platform.machine()}")
    if memory_cgroup.place() is not None:
        assert "memory: cgroup memory.max=2144 MB for the submission" in runner.sandbox_description()
        assert sandbox_check.main() == 0
        assert "memory: a cgroup per child" in capsys.readouterr().out
    monkeypatch.setenv(memory_cgroup.VARIABLE, "off")
    assert runner.sandbox_description().endswith("memory: per-process limit, memfd_create refused")
    assert sandbox_check.main() == 0
    out = capsys.readouterr().out
    assert "no memory cgroup here (switched off (KIN_MEMORY_CGROUP=off))" in out
    assert "refuses memfd_create" in out


def refused_with_enosys(program: bytes) -> set[int]:
    """The syscall numbers the filter answers with ENOSYS (a JEQ, then RET ERRNO|ENOSYS)."""
    code = decode(program)
    return {number for (op, _, _, number), following in zip(code, code[1:])
            if op == 0x15 and following == (0x06, 0, 0, 0x00050000 | 38)}


@pytest.mark.parametrize("machine", sorted(runner.SECCOMP_ARCHES))
def test_the_filter_refuses_memfd_create_only_without_a_cgroup(machine):
    _, numbers = runner.SECCOMP_ARCHES[machine]
    without = refused_with_enosys(runner.seccomp_filter(machine=machine))
    within = refused_with_enosys(runner.seccomp_filter(machine=machine, memory_cgroup=True))
    assert {numbers["memfd_create"], numbers["memfd_secret"], numbers["shmget"]} <= without
    assert numbers["shmget"] in within and numbers["memfd_create"] not in within


# ---- the parts no machine here has: cgroup v2 files, systemd-run ------------------------------

def test_a_v2_cgroup_gets_its_limits_and_reports_the_oom_kill(tmp_path):
    """On a folder standing in for a cgroup v2 area (the kernel's files are plain files here)."""
    place = memory_cgroup.Place("cgroup v2", tmp_path, tmp_path)
    made = memory_cgroup.SubmissionCgroup(place, 608 * 2**20, 64)
    folder = made.folders[0]
    assert folder.parent == tmp_path and folder.name.startswith(f"kin-grader-{os.getpid()}-")
    settings = {path.name: path.read_text() for path in folder.iterdir()}
    assert settings == {"memory.max": str(608 * 2**20), "memory.oom.group": "1", "pids.max": "64"}
    assert made.exhausted() is None
    (folder / "memory.events").write_text("low 0\nhigh 0\nmax 7\noom 1\noom_kill 1\n")
    assert made.exhausted().startswith("used more than 608 MB in all its processes together")


def test_systemd_run_wraps_the_command_in_a_scope_with_the_limits():
    made = memory_cgroup.SubmissionCgroup(memory_cgroup.Place("systemd-run --user", None), 2**30, 64)
    command = made.wrap(["bwrap", "--", "python"])
    assert command[1:5] == ["--user", "--scope", "--quiet", "--collect"]
    assert f"--unit={made.name}" in command
    assert {"MemoryMax=1073741824", "MemorySwapMax=0", "TasksMax=64"} <= set(command)
    assert command[-4:] == ["--", "bwrap", "--", "python"]
    made.join()   # nothing to join: systemd moves the process
    assert made.remove() and made.oom_kills() == 0
