"""Is there a working sandbox here? If not: why, what to do, and the opt-in.

Student code is graded only inside bubblewrap. Where bwrap is missing or cannot
make its namespaces, nothing is graded unless the TA asks for limits only
(``--unsandboxed`` or ``KIN_SANDBOX=limits-only``); then every output says so
(``LIMITS_ONLY_NOTICE``). The probe and the TA's message are in
``sandbox/probe.py`` (``probe()``, ``explain(probe)``; their names are importable
from here too); ``memory_report()`` says how a submission's memory is bounded
(``sandbox/memory_cgroup.py``). ``python -m autograder.grader.sandbox_check``
prints both (exit 5 where nothing would be graded). Standard library only.
Design notes: docs/internals.md, section autograder/grader/sandbox_check.py.
"""
from __future__ import annotations

import sys

from .limits import Limits
from .sandbox import memory_cgroup
from .sandbox.bubblewrap import sandbox_description
# The probe lives in sandbox/probe.py (bubblewrap imports it); its names are read here too.
from .sandbox.probe import (LIMITS_ONLY, LIMITS_ONLY_NOTICE, OPT_IN, PROBE, VARIABLE,  # noqa: F401
                            Probe, SandboxUnavailable, cause_of, causes, explain, in_container,
                            limits_only_requested, probe)

NO_SANDBOX = 5                  # exit status of main() where nothing would be graded (as the CLI's)


def memory_report(limit_bytes: int, processes: int, address_space_bytes: int) -> str:
    """How all of a submission's processes together are bounded in memory here, for a TA.

    ``limit_bytes`` is the cgroup's limit, ``processes`` and
    ``address_space_bytes`` the per-child limits (``runner.Limits``).
    """
    found = memory_cgroup.place()
    if found is not None:
        where = found.memory if found.memory is not None else "a systemd scope per child"
        return (f"memory: a cgroup per child ({found.kind}, under {where}): "
                f"memory.max = {limit_bytes // 2**20} MB for all of a submission's processes "
                "together, no swap" + (f", pids.max = {processes}" if found.pids or found.memory is None
                                       else "") +
                "; an OOM kill there is the case's failure")
    return (f"memory: no memory cgroup here ({memory_cgroup.why_not()}). Fallback: the seccomp "
            "filter refuses memfd_create and shmget, bubblewrap size-limits the sandbox's tmpfs mounts, "
            f"so a submission's memory is bounded only by processes x address space = {processes} x "
            f"{address_space_bytes // 2**20} MB. For one limit on all of it, grade as root where "
            "/sys/fs/cgroup is writable (a container: --privileged, or a cgroup namespace with the "
            "memory controller delegated), or as a user whose systemd runs "
            "`systemd-run --user --scope -p MemoryMax=1G true`")


def main() -> int:
    """Print what would confine a submission here; NO_SANDBOX if nothing would be graded."""
    limits = Limits()
    try:
        print(sandbox_description())
        status = 0
    except SandboxUnavailable as refusal:
        print(refusal)
        status = NO_SANDBOX
    print(memory_report(limits.submission_memory_bytes, limits.processes, limits.memory_bytes))
    return status


if __name__ == "__main__":
    sys.exit(main())
