"""The reference solution written out as one student-style .py submission.

Built at test time from autograder/reference/ (through the same
``solution_source`` the nbgrader notebooks use), so no copy of the reference
is committed as a submission file.
"""
from pathlib import Path

from autograder.grader.reference_source import solution_source
from kinlib.assignment import FUNCTION_NAMES


def reference_submission_text() -> str:
    """The reference of every assignment function (no bonus) in one module, calling each other by name."""
    return "\n\n".join(solution_source(name) for name in FUNCTION_NAMES)


def write_reference_submission(path) -> Path:
    path = Path(path)
    path.write_text(reference_submission_text(), encoding="utf-8")
    return path
