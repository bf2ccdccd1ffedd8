"""How a case's answer is judged, and the cases themselves, built once per process.

``judge(case, message, error)`` runs the case's check on what came back from
the child (a check that raises is a failed case, never a crashed grader);
``cases_of(name, seed)`` is ``cases_for(name, seed)`` kept for the rest of the
process. Grading (``grade``), the budgets' measurement of the reference
(``budgets``) and nbgrader's cells (``nbgrader_checks``) judge the same way.
"""
from __future__ import annotations

from .cases import cases_for, common, decode_reply


def judge(case, message: dict | None, error: str | None) -> tuple[bool, str]:
    """Run a case's check on what came back; a check that fails is a failed case."""
    try:
        passed, feedback = case.check(decode_reply(message, error), case)
    except Exception as problem:  # noqa: BLE001 - garbage answers must not crash grading
        return False, f"the answer could not be checked: {type(problem).__name__}: {problem}"
    return bool(passed), str(feedback)


_CASES = {}


def cases_of(name: str, seed: int):
    """``cases_for(name, seed)``, built once per process (and course-data folder).

    Building the cases computes the reference's expected values (about a
    second for all twelve functions); a batch reuses them. Grading never
    changes a Case: its arguments reach the child as JSON, and ``payload``
    registers the same callables under the same ids every time.
    """
    key = (name, seed, str(common.COURSE_DATA))
    if key not in _CASES:
        _CASES[key] = cases_for(name, seed)
    return _CASES[key]
