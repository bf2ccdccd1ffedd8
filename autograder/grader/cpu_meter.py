"""How much CPU a case uses, read by the grader: ``ProcessTreeClock`` and ``CaseMeter``.

The child's own reports are never used (the submission runs in it and could
forge them): the clock reads the child's processes from /proc, and the meter
adds the grader's own work for the case. ``CaseMeter.check`` raises
CpuExhausted past the case's budget; ``idle_seconds`` tells a hang (sleep,
input) from a busy machine. ``_time_limit`` and ``_cpu_limit`` (the one
``interval_timer`` of the grader) end the grader's own work for a case too.
"""
from __future__ import annotations

import contextlib
import os
import signal
import threading
import time


class CaseTimeout(Exception):
    """The case's wall guard (or the load's) passed: a hang, or a busy machine."""


class CpuExhausted(CaseTimeout):
    """The case (the child's processes and the grader's work for it) used up its CPU budget."""


CLOCK_TICKS = os.sysconf("SC_CLK_TCK")


def _stat_fields(pid: int) -> list[str] | None:
    """/proc/<pid>/stat after the command name (field 3, the state, first); None if gone."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as file:
            text = file.read().decode(errors="replace")
    except OSError:
        return None
    return text[text.rindex(")") + 2:].split()


def _schedstat_ns(pid: int) -> int:
    """Nanoseconds the threads of ``pid`` ran or waited to run (/proc/<pid>/task/*/schedstat)."""
    total = 0
    try:
        tasks = os.listdir(f"/proc/{pid}/task")
    except OSError:
        return 0
    for task in tasks:
        try:
            with open(f"/proc/{pid}/task/{task}/schedstat") as file:
                running, waiting = file.read().split()[:2]
            total += int(running) + int(waiting)
        except (OSError, ValueError):
            pass
    return total


class ProcessTreeClock:
    """CPU seconds used by a child and all its descendants, read by the grader from /proc.

    The child's own reports are not used: the submission runs in the child
    and could forge them. /proc/<pid>/stat gives user + system time of each
    process (all its threads) and of its children that exited and were
    reaped; the tree is found again every second (processes forked later).
    """

    RESCAN_SECONDS = 1.0

    def __init__(self, root: int):
        self.root = root
        self.pids = {root}
        self._scanned = -self.RESCAN_SECONDS
        self._last = 0.0

    def _rescan(self):
        parents = {}
        for entry in os.listdir("/proc"):
            if entry.isdigit():
                fields = _stat_fields(int(entry))
                if fields is not None:
                    parents.setdefault(int(fields[1]), []).append(int(entry))
        tree, todo = set(), [self.root]
        while todo:
            pid = todo.pop()
            if pid not in tree:
                tree.add(pid)
                todo += parents.get(pid, [])
        self.pids = tree
        self._scanned = time.monotonic()

    def cpu_seconds(self) -> float:
        if time.monotonic() - self._scanned >= self.RESCAN_SECONDS:
            self._rescan()
        ticks = 0
        for pid in self.pids:
            fields = _stat_fields(pid)
            if fields is not None:   # utime, stime, cutime, cstime
                ticks += sum(int(value) for value in fields[11:15])
        # Never backwards: a process that exited before its parent reaped it drops out a moment.
        self._last = max(self._last, ticks / CLOCK_TICKS)
        return self._last

    def active_seconds(self) -> float:
        """Seconds the tree's threads ran or waited for a CPU (not sleeping)."""
        return sum(_schedstat_ns(pid) for pid in self.pids) / 1e9


def _grader_active_seconds() -> float:
    try:
        with open("/proc/thread-self/schedstat") as file:
            running, waiting = file.read().split()[:2]
        return (int(running) + int(waiting)) / 1e9
    except (OSError, ValueError):
        return 0.0


class CaseMeter:
    """The CPU time one case uses: the child's processes plus the grader's own work for it.

    ``check()`` raises CpuExhausted past the budget; the grader calls it while
    it waits for the child (every POLL_SECONDS) and when an answer arrives.
    """

    def __init__(self, clock: ProcessTreeClock, budget: float):
        self.clock, self.budget = clock, budget
        self._overhead = 0.0   # the grader's time spent reading /proc here
        self._child_start = clock.cpu_seconds()
        self._grader_start = time.thread_time()
        self._wall_start = time.monotonic()
        self._active_start = clock.active_seconds() + _grader_active_seconds()

    def child_seconds(self) -> float:
        return self.clock.cpu_seconds() - self._child_start

    def grader_seconds(self) -> float:
        return time.thread_time() - self._grader_start - self._overhead

    def cpu_seconds(self) -> float:
        entered = time.thread_time()
        try:
            return self.child_seconds() + self.grader_seconds()
        finally:
            self._overhead += time.thread_time() - entered

    def check(self):
        if self.cpu_seconds() > self.budget:
            raise CpuExhausted()

    def idle_seconds(self) -> float:
        """Wall time in which neither the child nor the grader ran or waited for a CPU:
        the submission slept or blocked (a load on the machine shows as waiting, not idle)."""
        active = self.clock.active_seconds() + _grader_active_seconds() - self._active_start
        return max(0.0, time.monotonic() - self._wall_start - active)


def _time_limit(deadline: float):
    """Raise CaseTimeout when ``deadline`` passes, even inside the grader's own work.

    The child can make the grader compute (a reference's Jacobian of a
    3000-bone chain runs for minutes, all grader-side); reads and writes on
    the pipes end at the deadline by themselves, this ends the computing.
    It needs SIGALRM, so it works in the main thread only, and only when no
    one else uses the timer; elsewhere the grader's own work is not timed.
    """
    return interval_timer(signal.ITIMER_REAL, signal.SIGALRM, deadline - time.monotonic(),
                           CaseTimeout)


def _cpu_limit(seconds: float):
    """Raise CpuExhausted when the grader itself has computed ``seconds`` of CPU
    (ITIMER_PROF), e.g. a reference the child called on a huge input. As
    _time_limit: main thread only, and only when no one else uses the timer."""
    return interval_timer(signal.ITIMER_PROF, signal.SIGPROF, seconds, CpuExhausted)


@contextlib.contextmanager
def interval_timer(timer: int, signum: int, seconds: float, stop: type[Exception]):
    """Raise ``stop()`` when ``timer`` (an ITIMER_*, delivering ``signum``) has run
    ``seconds`` (at least 1 ms); nothing where it cannot be used (see _time_limit).
    The one timer of the grader: the runner's limits and nbgrader's cells use it."""
    usable = (threading.current_thread() is threading.main_thread()
              and signal.getsignal(signum) == signal.SIG_DFL
              and signal.getitimer(timer) == (0.0, 0.0))
    if not usable:
        yield
        return

    def expire(signum, frame):
        raise stop()

    previous = signal.signal(signum, expire)
    try:
        signal.setitimer(timer, max(seconds, 0.001))
        yield
    finally:
        try:
            signal.setitimer(timer, 0)
        finally:
            signal.signal(signum, previous)
