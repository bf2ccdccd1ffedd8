"""The reference solution written out as one student-style .py submission.

Built at test time from autograder/reference/, so no copy of the reference
is committed as a submission file.
"""
from pathlib import Path

from kinlib.assignment import FUNCTION_NAMES

REFERENCE = Path(__file__).resolve().parents[1] / "autograder" / "reference"
HEADER = """import numpy as np
from kinlib.assignment.kinematics_jacobian import H
from kinlib.assignment.line_search import MAX_HALVINGS
"""


def reference_submission_text() -> str:
    """The ten reference functions in one module, calling each other by name."""
    parts = [HEADER]
    for name in FUNCTION_NAMES:
        lines = (REFERENCE / f"{name}.py").read_text().splitlines()
        parts.append("\n".join(line for line in lines if not line.startswith(
            ("from .", "from kinlib", "import numpy", "@specified_by"))))
    return "\n\n".join(parts) + "\n"


def write_reference_submission(path) -> Path:
    path = Path(path)
    path.write_text(reference_submission_text(), encoding="utf-8")
    return path
