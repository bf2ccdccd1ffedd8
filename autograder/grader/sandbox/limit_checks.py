"""How often the grader checks a case's CPU budget and memory while it talks to the child.

``runner.Child`` checks both each time it waits on the child's pipes and
after each message it parses (``CaseMeter.check`` reads /proc for every
process of the child's tree; the memory cgroup's OOM count is a file too).
While the child sleeps the grader wakes every ``runner.POLL_SECONDS``
(0.05 s) to check. But while it serves the child's calls into a reference
(a Jacobian case calls ``transformed_tips`` hundreds of times) it waited
and parsed thousands of times a second, and the checks cost a fifth of a
CPU second per submission, reading numbers that change once a clock tick
(/proc counts CPU time in ticks of 0.01 s).

``LimitChecks.due()`` says whether ``CHECK_SECONDS`` have passed since the
last check: the checks then happen at least every 0.01 s while the grader
is busy with the child, five times as often as while it waits, and a
budget is never overrun by more than about one tick more than before. The
limits themselves are unchanged, and so are the checks that decide a case:
the meter's reading when the case starts and ends, and the check when the
answer arrives (``runner._receive_answer``), are never skipped; the
kernel's RLIMIT_CPU and the grader's SIGPROF timer (``runner._cpu_limit``)
stay behind them.
"""
import math
import time

CHECK_SECONDS = 0.01   # one tick of /proc's CPU times (CLK_TCK = 100)


class LimitChecks:
    """``due()`` is True at most once every ``CHECK_SECONDS`` (the first time always)."""

    def __init__(self, every: float = CHECK_SECONDS):
        self.every = every
        self._last = -math.inf

    def due(self) -> bool:
        now = time.monotonic()
        if now - self._last < self.every:
            return False
        self._last = now
        return True
