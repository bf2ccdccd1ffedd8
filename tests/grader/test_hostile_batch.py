"""A grading worker killed with SIGKILL (kill -9, the OOM killer) loses one submission, not the batch
(issue 24, D5; autograder/grader/workers.py).

The attack: a worker process is killed while it grades. Here a submission
holds the grading up in its load until the test releases it: it names its
process ``kin-wait-<tag>`` (visible in /proc from outside the sandbox) and
waits for SIGUSR1. The test waits for that process to appear (a state, not
a time), kills the worker above it, or releases it. Then: the batch
finished, every other submission has its correct score, the killed one was
graded again in a fresh worker (and scored normally when not killed again),
and one killed every time is marked "not graded: the grading worker died
twice (signal 9)" with exit status 4.
"""
import json
import os
import signal
import time
from pathlib import Path

import pytest

from autograder.grader import cli, runner, summary, workers
from test_batch import ONE_FUNCTION, _cli, _rows

RIGHT = '''import numpy as np


def euler_angles_to_transform(xzx):
    twist1, bend, twist2 = np.radians(np.asarray(xzx, dtype=float).reshape(3))

    def rx(a):
        return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])

    def rz(a):
        return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])

    T = np.eye(4)
    T[:3, :3] = rx(twist2) @ rz(bend) @ rx(twist1)
    return T
'''
RIGHT_POINTS = 8.0   # euler_angles_to_transform's points, the rest not written

WAITS = '''

import ctypes
import signal


def _wait_for_the_test():
    """Name this process kin-wait-{tag} and wait (at most 10 minutes) for SIGUSR1."""
    ctypes.CDLL(None).prctl(15, b"kin-wait-{tag}", 0, 0, 0)   # PR_SET_NAME
    signal.pthread_sigmask(signal.SIG_BLOCK, {{signal.SIGUSR1}})
    return signal.sigtimedwait({{signal.SIGUSR1}}, 600)


_released = _wait_for_the_test()
'''


def _waiting(tag: str) -> str:
    """RIGHT, holding every load of it up until the test sends SIGUSR1."""
    assert len(f"kin-wait-{tag}") <= 15, "Linux keeps 15 characters of a process's name"
    return RIGHT + WAITS.format(tag=tag)


def _stat(pid) -> tuple[str, str, int] | None:
    """(name, state, parent) of a process, from /proc/PID/stat; None once it is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
        state, parent = text.rsplit(")", 1)[1].split()[:2]
        return text[text.index("(") + 1:text.rindex(")")], state, int(parent)
    except (OSError, IndexError, ValueError):
        return None


def _parent(pid: int) -> int | None:
    found = _stat(pid)
    return found[2] if found else None


def _named(prefix: str) -> dict[int, str]:
    """{pid: name} of the live processes (zombies left out) whose name starts with ``prefix``."""
    found = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            stat = _stat(entry)
            if stat and stat[0].startswith(prefix) and stat[1] != "Z":
                found[int(entry)] = stat[0]
    return found


def _signal(pid: int, signum: int) -> bool:
    """Send ``signum`` to ``pid``; False if it is gone already."""
    try:
        os.kill(pid, signum)
        return True
    except ProcessLookupError:
        return False


def _worker_of(pid: int, grader: int) -> int | None:
    """The grader's worker process that ``pid`` descends from."""
    while pid not in (None, 0, 1):
        parent = _parent(pid)
        if parent == grader:
            return pid
        pid = parent
    return None


def _run_killing(grader, kills: dict[str, int], deadline_seconds=1500) -> tuple[str, str, dict, list]:
    """Wait for ``grader`` to finish; meanwhile, each time a submission tagged T starts
    waiting, kill its worker with SIGKILL while T has had fewer than ``kills[T]`` kills,
    else release it. Returns (stdout, stderr, kills done per tag, the tagged processes
    still alive after the grader ended: killed then)."""
    done, handled = {tag: 0 for tag in kills}, set()
    deadline = time.monotonic() + deadline_seconds   # a hang guard only: we wait for states
    try:
        while grader.poll() is None:
            assert time.monotonic() < deadline, "the batch did not finish"
            for pid, name in _named("kin-wait-").items():
                tag = name[len("kin-wait-"):]
                if pid in handled or tag not in kills:
                    continue
                handled.add(pid)
                worker = _worker_of(pid, grader.pid)
                if done[tag] < kills[tag] and worker is not None:
                    done[tag] += _signal(worker, signal.SIGKILL)
                else:
                    _signal(pid, signal.SIGUSR1)
            time.sleep(0.05)
        stdout, stderr = grader.communicate(timeout=60)
    finally:
        if grader.poll() is None:
            grader.kill()
            grader.wait()
        left = [pid for pid, name in _named("kin-wait-").items() if name[len("kin-wait-"):] in kills]
        for pid in left:   # ours, orphaned (limits-only mode: nothing ends a dead worker's child)
            _signal(pid, signal.SIGKILL)
    return stdout, stderr, done, left


@pytest.fixture(scope="module")
def killed_batch(tmp_path_factory):
    """Five small submissions graded with --workers 2: "twice" has its worker killed
    on its first try only, "always" on every try; the other three are left alone."""
    subs = tmp_path_factory.mktemp("killed-batch")
    (subs / "right.py").write_text(RIGHT)
    (subs / "wrong.py").write_text(ONE_FUNCTION)
    (subs / "right_too.py").write_text(RIGHT)
    (subs / "twice.py").write_text(_waiting("twice"))
    (subs / "always.py").write_text(_waiting("always"))
    out = subs / "out"
    grader = _cli(*sorted(subs.glob("*.py")), "--out", out, "--workers", "2")
    stdout, stderr, kills, left = _run_killing(grader, {"twice": 1, "always": workers.ATTEMPTS})
    return grader.returncode, stdout, stderr, kills, out, left


def test_a_killed_worker_loses_nothing_else_and_the_batch_finishes(killed_batch):
    status, stdout, stderr, kills, out, left = killed_batch
    assert kills == {"twice": 1, "always": 2}, stderr   # the attack happened, as planned
    if runner.sandbox_mode() == "bubblewrap":   # a dead worker's sandboxed child dies with it
        assert left == []
    assert "Traceback" not in stderr and "BrokenProcessPool" not in stderr, stderr
    rows = _rows(out)
    assert sorted(rows) == ["always", "right", "right_too", "twice", "wrong"]
    assert {name: float(rows[name]["automatic_score"]) for name in ("right", "right_too", "wrong")} == {
        "right": RIGHT_POINTS, "right_too": RIGHT_POINTS, "wrong": 0.0}
    for name in ("right", "right_too", "wrong"):   # each graded once, normally
        results = json.loads((out / name / "results.json").read_text())
        assert "worker_died" not in results["extra_data"] and not (out / name / "not-graded.json").exists()


def test_a_submission_whose_worker_died_once_is_graded_again_normally(killed_batch):
    status, stdout, stderr, kills, out, _ = killed_batch
    assert "warning: the worker grading twice died (signal 9); grading it again in a fresh worker" in stderr
    assert float(_rows(out)["twice"]["automatic_score"]) == RIGHT_POINTS
    results = json.loads((out / "twice" / "results.json").read_text())
    assert results["extra_data"]["by_function"]["euler_angles_to_transform"]["score"] == RIGHT_POINTS
    assert not (out / "twice" / "not-graded.json").exists()


def test_a_submission_whose_worker_dies_every_time_is_marked_lost_and_exits_4(killed_batch):
    status, stdout, stderr, kills, out, _ = killed_batch
    assert status == cli.FAILED, stderr
    why = "not graded: the grading worker died twice (signal 9)"
    assert _rows(out)["always"]["automatic_score"] == "not graded"
    lost = json.loads((out / "always" / "not-graded.json").read_text())
    assert lost["extra_data"]["worker_died"] == why and why in lost["output"]
    assert lost["extra_data"]["source"] == str((out.parent / "always.py").resolve())
    assert not (out / "always" / "results.json").exists()
    [row] = [line for line in stdout.splitlines() if line.startswith("always ")]
    assert row.split(None, 1)[1] == why   # the table marks it
    assert "1 submission(s) LOST" in stderr and f"always ({why})" in stderr
    assert (out / "regrade.txt").read_text() == f"always\t{(out.parent / 'always.py').resolve()}\n"


def test_the_class_summary_marks_the_lost_submission(killed_batch, capsys):
    status, stdout, stderr, kills, out, _ = killed_batch
    assert summary.main([str(out)]) == 0
    report = capsys.readouterr().out
    assert report.startswith("4 graded, 1 not graded (regrade: always)")
    assert "  always: not graded: the grading worker died twice (signal 9)" in report.splitlines()[1]
    assert summary.read_batch(out)[0]["twice"]["score"] == RIGHT_POINTS


def test_one_worker_also_grades_each_submission_in_a_worker_that_may_die(tmp_path):
    (tmp_path / "twice.py").write_text(_waiting("single"))
    (tmp_path / "wrong.py").write_text(ONE_FUNCTION)
    out = tmp_path / "out"
    grader = _cli(tmp_path / "twice.py", tmp_path / "wrong.py", "--out", out, "--workers", "1", "--quiet")
    stdout, stderr, kills, _ = _run_killing(grader, {"single": 1})
    assert kills == {"single": 1}, stderr
    assert grader.returncode == 0, stderr
    assert {name: float(row["automatic_score"]) for name, row in _rows(out).items()} == {"twice": RIGHT_POINTS,
                                                                               "wrong": 0.0}
    assert "warning: the worker grading twice died (signal 9)" in stderr


# ---- the worker pool alone (no grading: cheap) ----------------------------------------

def _dies_while_marked(marker: str, value: int) -> dict:
    """Kill this worker while ``marker`` holds a number > 0 (counted down), else answer."""
    path = Path(marker)
    left = int(path.read_text())
    if left > 0:
        path.write_text(str(left - 1))
        os.kill(os.getpid(), signal.SIGKILL)
    return {"value": value}


def test_only_the_dead_workers_task_is_counted_and_the_others_never_restart(tmp_path):
    tasks = []
    for k, deaths in enumerate((0, 1, 0, 2, 0, 0)):
        marker = tmp_path / f"task{k}"
        marker.write_text(str(deaths))
        tasks.append(workers.Task(f"task{k}", (str(marker), k)))
    finished, lost, died = {}, {}, []
    workers.grade_in_workers(tasks, _dies_while_marked, 2,
                             finished=lambda task, result: finished.setdefault(task.name, result["value"]),
                             lost=lambda task, how: lost.setdefault(task.name, how),
                             died=lambda task, how: died.append((task.name, how)))
    assert finished == {"task0": 0, "task1": 1, "task2": 2, "task4": 4, "task5": 5}
    assert lost == {"task3": "signal 9"}
    assert sorted(died) == [("task1", "signal 9"), ("task3", "signal 9")]   # once each: never the others
