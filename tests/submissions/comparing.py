"""How the corpus checker compares a snippet's recorded values with the reference's.

``run_case(case, fn)`` records what one call did (its value, or an ``Outcome``:
it raised or ran out of time); ``compare(ref, sub, tol, key_tol)`` says how the
snippet's record differs from the reference's, if it does: numbers and arrays
within ``tol`` (``TOLERANCES``, ``KEY_TOLERANCES``), line-search steps
(``Step``) as the spec allows them, everything else exactly.
"""
from __future__ import annotations

import math
import signal

import numpy as np

TOL = 1e-10
TOLERANCES = {"kinematics_jacobian": 1e-6}                 # whole target
KEY_TOLERANCES = {"chained": {"grad": 1e-5, "J": 1e-6}}    # entries of a case, by mode
CASE_SECONDS = 5.0                       # time allowed per case, except:
CASE_SECONDS_BY_TARGET = {"line_search": 1.0}  # the reference needs < 10 ms per case
LS_MIN_HALVINGS, LS_MAX_HALVINGS = 30, 100



# ---------------------------------------------------------------------------
# Running a case: timer, exceptions
# ---------------------------------------------------------------------------

class Outcome:
    """A call that did not return: it raised, or it ran out of time."""

    def __init__(self, kind: str, detail: str = ""):
        self.kind, self.detail = kind, detail

    def __eq__(self, other):
        return isinstance(other, Outcome) and self.kind == other.kind

    def __repr__(self):
        return self.kind + (f" ({self.detail})" if self.detail else "")


class _Timeout(BaseException):  # BaseException: a submission's `except Exception` can't eat it
    pass


def _on_alarm(signum, frame):
    raise _Timeout()


def run_case(case, fn, seconds=CASE_SECONDS):
    old = signal.signal(signal.SIGALRM, _on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        with np.errstate(all="ignore"):
            return case(fn)
    except _Timeout:
        return Outcome("timed out", f"> {seconds:g} s")
    except Exception as error:  # noqa: BLE001 - a submission may raise anything
        return Outcome(f"raises {type(error).__name__}", str(error)[:80])
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


# ---------------------------------------------------------------------------
# Comparing what a case recorded
# ---------------------------------------------------------------------------

class Step:
    """A line-search result with what is needed to judge it against the spec."""

    def __init__(self, sigma, max_step, descends):
        self.sigma, self.max_step, self.descends = sigma, float(max_step), bool(descends)

    def __repr__(self):
        return f"sigma={self.sigma!r}"


def _halvings(sigma, max_step):
    k = math.log2(max_step / sigma)
    return int(round(k)) if abs(k - round(k)) < 1e-9 else None


def compare_step(ref: Step, sub: Step):
    """None if ``sub`` is a step the spec allows where the reference gives ``ref``."""
    try:
        s = float(sub.sigma)
    except (TypeError, ValueError):
        return f"returned {sub.sigma!r}, not a float"
    r = ref.sigma
    if s == r:
        return None
    # Another cap from 30 to 100 halvings: below max_step/2^30 either may give up ...
    if s == 0.0 and r > 0 and _halvings(r, ref.max_step) > LS_MIN_HALVINGS:
        return None
    # ... or a larger cap may still find a strictly lower step the reference did not try.
    if r == 0.0 and s > 0 and sub.descends:
        k = _halvings(s, ref.max_step)
        if k is not None and 64 < k <= LS_MAX_HALVINGS:
            return None
    return f"sigma {s!r} instead of {r!r}"


def compare(ref, sub, tol, key_tol, path="value"):
    """Return (difference or None, max numeric difference)."""
    if isinstance(ref, Outcome) or isinstance(sub, Outcome):
        if isinstance(ref, Outcome) and isinstance(sub, Outcome) and ref == sub:
            return None, 0.0
        return f"{path}: {_short(sub)} where the reference gives {_short(ref)}", math.inf
    if isinstance(ref, Step):
        if not isinstance(sub, Step):
            return f"{path}: {sub!r} instead of a step", math.inf
        return compare_step(ref, sub), 0.0
    if isinstance(ref, dict):
        worst = 0.0
        for key in ref:
            if key not in sub:
                return f"{path}: {key} missing", math.inf
            problem, diff = compare(ref[key], sub[key], key_tol.get(key, tol), key_tol, key)
            if problem:
                return problem, diff
            worst = max(worst, diff)
        return None, worst
    if isinstance(ref, (bool, str)):
        if ref != sub:
            return f"{path}: {sub!r} instead of {ref!r}", math.inf
        return None, 0.0
    # numbers and arrays
    try:
        a = np.asarray(ref, dtype=float)
        b = np.asarray(sub, dtype=float)
    except (TypeError, ValueError):
        return f"{path}: {type(sub).__name__} is not numeric", math.inf
    if a.shape != b.shape:
        return f"{path}: shape {b.shape} instead of {a.shape}", math.inf
    finite = np.isfinite(a)
    if not np.array_equal(np.isfinite(b), finite) or not np.array_equal(a[~finite], b[~finite]):
        return f"{path}: non-finite entries (nan/inf) differ", math.inf
    diff = float(np.max(np.abs(a[finite] - b[finite]), initial=0.0))
    if diff > tol:
        return f"{path}: max |diff| {diff:.3g} > {tol:g}", diff
    return None, diff


def _short(value):
    text = repr(value)
    return text if len(text) < 60 else text[:57] + "..."


