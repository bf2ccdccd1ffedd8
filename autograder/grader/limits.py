"""What a submission's grading child may use: ``Limits``.

A case's real limit is its CPU budget (``budgets.py``); the wall-clock limits
only catch hangs (``Limits.wall_guard``) and are several times larger, so a
busy machine does not cost points.
"""
from __future__ import annotations

from dataclasses import dataclass

WALL_FACTOR = 10          # a case's wall guard is this many times its CPU budget ...
MIN_WALL_GUARD = 30.0     # ... and at least this many seconds


@dataclass(frozen=True)
class Limits:
    """What a submission may use. A case's real limit is its CPU budget
    (``autograder.grader.budgets``: a multiple of the reference's CPU time on this
    machine, measured at grading time); the wall-clock limits only catch hangs
    and are several times larger, so a busy machine does not cost points."""
    case_seconds: float | None = None   # wall guard of one case; None: WALL_FACTOR x its budget, >= 30 s
    case_cpu_seconds: float = 10.0    # CPU budget of a case that has none of its own (see budgets.py)
    function_seconds: float = 20.0    # after a case failed on time, no new child once the function's
                                      # cases were charged this much (CPU, plus time spent hanging idle)
    load_seconds: float = 120.0       # wall guard to start and import the submission
    load_cpu_seconds: float = 20.0    # CPU time to start and import the submission
    cpu_seconds: int = 120            # RLIMIT_CPU of one child (raised to cover the budgets of its cases)
    memory_bytes: int = 2 * 2**30     # address space of the child
    file_bytes: int = 16 * 2**20      # largest file the child may write
    processes: int = 64               # RLIMIT_NPROC of the child's own uid (see sandbox_uid)
    open_files: int = 64              # RLIMIT_NOFILE: bounds memfds and pipes x file_bytes
    tmp_bytes: int = 64 * 2**20       # size of the sandbox's /tmp (bubblewrap; tmpfs is RAM)

    @property
    def submission_memory_bytes(self) -> int:
        """The memory limit of all of a child's processes together (its cgroup's
        memory.max, ``sandbox/memory_cgroup.py``): 2144 MB by default.

        The argument: an honest submission runs in the one child process, whose
        memory fits in its address space (``memory_bytes``), and may fill its /tmp
        (``tmp_bytes``, a tmpfs: RAM charged to the cgroup); 32 MB more cover
        bubblewrap's own two processes, page tables and pipe buffers. So nothing
        that grades under the per-process limits meets this one, while forking,
        memfds, shared memory and tmpfs files cannot add up past it.
        """
        return self.memory_bytes + self.tmp_bytes + 32 * 2**20

    def wall_guard(self, budget: float) -> float:
        """Wall seconds after which a case with ``budget`` CPU seconds is stopped as a hang."""
        if self.case_seconds is not None:
            return self.case_seconds
        return max(MIN_WALL_GUARD, WALL_FACTOR * budget)
