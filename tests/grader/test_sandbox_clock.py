"""``forks.SandboxClock``: the processes of a submission's sandbox, found from its memory cgroup.

The CPU meters of every case read the processes of the sandbox; the clock
finds them again every second from the cgroup's list (one file) instead of
every process's /proc stat file. What it finds must be what the /proc scan
of the sandbox's process tree finds (bubblewrap, the zygote, the child),
and without a cgroup it is that scan.
"""
import json

import pytest

from autograder.grader import runner
from autograder.grader.sandbox import forks
from conftest import require


@pytest.fixture(scope="module")
def live_child(tmp_path_factory):
    """A grading child forked in a sandbox, waiting for its job."""
    require(forks.available(), "one sandbox per submission needs bubblewrap and the grader as root")
    statements = tmp_path_factory.mktemp("clock") / "submission.json"
    statements.write_text(json.dumps([]))
    with forks.SubmissionSandbox(statements, runner.Limits()) as sandbox:
        child = sandbox.child(runner.Limits())
        try:
            yield child
        finally:
            child.kill()


def test_the_cgroup_lists_the_processes_the_proc_scan_finds(live_child):
    require(live_child.memory is not None, "a memory cgroup (cgroup v1 or v2)")
    by_cgroup = forks.SandboxClock(live_child.sandbox.process.pid, live_child.memory)
    by_proc = runner.ProcessTreeClock(live_child.sandbox.process.pid)
    by_cgroup._rescan()
    by_proc._rescan()
    assert len(by_proc.pids) >= 3   # bubblewrap, the zygote, the child (and bwrap's own helper)
    assert by_cgroup.pids == by_proc.pids


def test_without_a_cgroup_the_clock_scans_proc(live_child):
    clock = forks.SandboxClock(live_child.sandbox.process.pid, None)
    clock._rescan()
    by_proc = runner.ProcessTreeClock(live_child.sandbox.process.pid)
    by_proc._rescan()
    assert clock.pids == by_proc.pids
    assert clock.cpu_seconds() >= 0.0
