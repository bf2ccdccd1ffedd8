"""The ``tests`` rows of Gradescope's results.json (``Report.gradescope``).

One row per case (``case_row``), named ``function/case``, with its points,
its feedback and what the student's code printed; a hidden case is shown
``after_published``. A function that is not written yet (its answer is still
the released stub: ``Part.not_written``) ran no case, so it gets one row
(``not_written_row``) instead of one failed row per case::

    {"name": "forward_kinematics", "score": 0.0, "max_score": 12.0, "status": "failed",
     "output": "forward_kinematics is not written yet: ...; none of its 9 cases ran",
     "visibility": "visible"}

named by the function alone (``name.split("/")[0]`` is still the function, as
``summary`` reads it), worth what its cases are worth, so the rows still add
up to the 100 points.
"""
from __future__ import annotations


def case_row(case) -> dict:
    """The row of one graded case (a ``grade.CaseResult``)."""
    text = case.feedback
    if case.note:
        text = f"{case.note}\n{text}"
    if case.output:
        text += f"\n--- printed output ---\n{case.output}"
    return {"name": case.id, "score": round(case.points, 6),
            "max_score": round(case.max_points, 6),
            "status": "passed" if case.passed else "failed",
            "output": text,
            "visibility": "visible" if case.visible else "after_published"}


def not_written_row(function: str, cases: list, why: str) -> dict:
    """The one row of ``function``, not written yet: 0 of its cases' points, and ``why``."""
    return {"name": function, "score": 0.0,
            "max_score": round(sum(case.max_points for case in cases), 6),
            "status": "failed",
            "output": f"{why}; none of its {len(cases)} cases ran",
            "visibility": "visible"}


def gradescope_rows(cases: list, not_written: list, problems: dict) -> list[dict]:
    """The rows of a part's ``cases`` in grading order: one per case, and one per
    function of ``not_written`` (where its first case was), saying ``problems[function]``."""
    rows, done = [], set()
    for case in cases:
        if case.function not in not_written:
            rows.append(case_row(case))
        elif case.function not in done:
            done.add(case.function)
            of_function = [c for c in cases if c.function == case.function]
            rows.append(not_written_row(case.function, of_function,
                                        problems.get(case.function, f"{case.function} is not written yet")))
    return rows
