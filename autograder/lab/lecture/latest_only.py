"""LatestOnly: run a slow function on the latest of a stream of values, in a thread.

A mouse drag sends the kernel a target per mouse move, faster than an IK
solve and a redraw take on a big rig. Solving every one of them builds a
backlog that plays on for seconds after the mouse stops. Here the kernel's
message handler only hands the value over (``submit``: cheap), and one
worker thread solves and draws the newest value whenever it is free;
values that arrive while it works replace each other. So the view is at
most one solve behind the mouse, and settles one solve after it stops.

ipykernel sends widget messages from any thread (its IOPub socket is
thread-safe), so the worker may update widgets.
"""
from __future__ import annotations

import threading
import traceback

IDLE_EXIT_S = 10.0
"""The worker thread ends after this long without work (a new value starts another)."""


class LatestOnly:
    """``submit(value)`` runs ``work(value)`` soon, in a worker thread, newest value only.

    Parameters
    ----------
    work : callable, ``work(value)``
    on_error : callable, ``on_error(text)``, optional
        Called (in the worker) with the traceback when ``work`` raises.

    ``wait(timeout)`` blocks until every submitted value is done or
    superseded (for tests and benchmarks); ``done`` counts the values worked on.
    """

    def __init__(self, work, on_error=None):
        self._work, self._on_error = work, on_error
        self._condition = threading.Condition()
        self._pending, self._has_pending, self._busy = None, False, False
        self._thread = None
        self.done = 0

    def submit(self, value):
        with self._condition:
            self._pending, self._has_pending = value, True
            self._condition.notify_all()
            if self._thread is None:
                self._thread = threading.Thread(target=self._loop, name="kin-latest-only",
                                                daemon=True)
                self._thread.start()

    def _loop(self):
        while True:
            with self._condition:
                if not self._has_pending:
                    self._condition.wait(IDLE_EXIT_S)
                if not self._has_pending:            # idle: end; submit starts a new thread
                    self._thread = None
                    self._condition.notify_all()
                    return
                value, self._pending, self._has_pending = self._pending, None, False
                self._busy = True
            try:
                self._work(value)
            except Exception:                       # noqa: BLE001 - shown, the thread goes on
                if self._on_error is not None:
                    self._on_error(traceback.format_exc())
            finally:
                with self._condition:
                    self._busy = False
                    self.done += 1
                    self._condition.notify_all()

    @property
    def pending(self) -> bool:
        """A value is waiting (the worker will take it next)."""
        return self._has_pending

    def wait(self, timeout: float | None = None) -> bool:
        """Block until nothing is pending or running; False if ``timeout`` ran out first."""
        with self._condition:
            return self._condition.wait_for(lambda: not (self._has_pending or self._busy), timeout)
