"""How often the grader checks a case's CPU budget and memory while it talks to the child.

``LimitChecks.due()`` says whether ``CHECK_SECONDS`` (0.01 s, one tick of
/proc's CPU times) have passed since the last check.
``autograder.grader.child_process.Child`` asks it each time it waits on the
child's pipes and after each message it parses, so a child that calls into a
reference thousands of times a second no longer costs thousands of reads of
/proc. The limits are unchanged, and the checks that decide a case (when it
starts, ends and its answer arrives) are never skipped.

Design notes: docs/internals.md, section autograder/grader/sandbox/limit_checks.py.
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
