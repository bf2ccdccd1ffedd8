"""The two parts of a workbook's grade, and the words every front end says them in.

A submission's grade has two parts, reported apart and never added up by the grader:

* **automatic**: the assignment functions' cases, 100 points (``cases.POINTS``),
  graded alike by the CLI, nbgrader's test cells and Gradescope;
* **written questions**: answered in markdown, graded by hand in nbgrader. Their
  points are read from the notebooks' manually graded cells (``written_max_score``),
  never typed; it is None where no notebooks are installed (Gradescope, a pip install).

The words: ``scale_text``, ``automatic_text`` and ``written_text``, e.g.
``automatic 87.5 / 100; written questions 8 / 10 (by hand)``; CSV columns
``AUTOMATIC_COLUMNS`` and ``WRITTEN_COLUMNS``. A cell's part is nbgrader's own
split (``is_automatic``: a graded code cell; ``is_by_hand``: a graded markdown
or task cell).
Design notes: docs/internals.md, section autograder/grader/written.py.
"""
from __future__ import annotations

import functools
import json
from pathlib import Path

from .assignment_names import ASSIGNMENT, BONUS_ASSIGNMENT

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"
FOLDERS = {ASSIGNMENT: NOTEBOOKS / "source", BONUS_ASSIGNMENT: NOTEBOOKS / "bonus"}
GRADED_BY = "by hand in nbgrader"
# CSV columns, the same in grades.csv, lms.csv and nbgrader's export
AUTOMATIC_COLUMNS = ["automatic_score", "automatic_max_score"]
WRITTEN_COLUMNS = ["written_score", "written_max_score"]


def is_by_hand(cell: dict) -> bool:
    """True for a cell nbgrader has graded by hand: a task cell, or a graded markdown cell."""
    meta = cell.get("metadata", {}).get("nbgrader", {})
    return bool(meta.get("task")) or (bool(meta.get("grade")) and cell.get("cell_type") == "markdown")


def is_automatic(cell: dict) -> bool:
    """True for a graded code cell (nbgrader's ``code_score``)."""
    meta = cell.get("metadata", {}).get("nbgrader", {})
    return bool(meta.get("grade")) and not meta.get("task") and cell.get("cell_type") == "code"


def written_questions(folder: Path) -> dict[str, float]:
    """``{grade id: points}`` of the cells graded by hand in the notebooks of ``folder``
    (in file name order); raises ValueError naming the notebook and cell when a
    question's points are not a number."""
    questions = {}
    for path in sorted(Path(folder).glob("*.ipynb")):
        notebook = json.loads(path.read_text(encoding="utf-8"))
        for number, cell in enumerate(notebook.get("cells", []), 1):
            if not is_by_hand(cell):
                continue
            meta = cell["metadata"]["nbgrader"]
            points = meta.get("points")
            if isinstance(points, bool) or not isinstance(points, (int, float)) or points < 0:
                raise ValueError(f"{path}: cell {number} ({meta.get('grade_id', 'no grade id')}): "
                                 f"points {points!r} is not a number of points")
            questions[meta.get("grade_id", f"{path.stem}-cell-{number}")] = float(points)
    return questions


@functools.lru_cache(maxsize=None)
def written_max_score(assignment: str = ASSIGNMENT) -> float | None:
    """The written questions' points of ``assignment`` ("workbook" or "bonus"), summed
    from its notebooks; None where the notebooks are not here."""
    folder = FOLDERS[assignment]
    if not any(folder.glob("*.ipynb")):
        return None
    return round(sum(written_questions(folder).values()), 6)


def automatic_text(score: float, max_score: float) -> str:
    """``automatic 87.5 / 100``."""
    return f"automatic {score:g} / {max_score:g}"


def written_text(max_score: float | None, score: float | None = None, prefix: str = "") -> str:
    """The written questions in words: ``written questions 8 / 10 (by hand)`` when graded
    (``score``), else ``written questions: graded by hand in nbgrader (10 points)``
    (without the number when ``max_score`` is None). ``prefix``: "bonus " for the bonus's."""
    if score is not None:
        return f"{prefix}written questions {score:g} / {max_score:g} (by hand)"
    points = f" ({max_score:g} points)" if max_score is not None else ""
    return f"{prefix}written questions: graded {GRADED_BY}{points}"


def scale_text(score: float, max_score: float, written_max: float | None,
               written_score: float | None = None) -> str:
    """Both parts in one line: ``automatic 87.5 / 100; written questions: graded by hand in
    nbgrader (10 points)``."""
    return f"{automatic_text(score, max_score)}; {written_text(written_max, written_score)}"


def written_json(assignment: str = ASSIGNMENT) -> dict:
    """What results.json says of the written questions: ``{"max_score": 10.0, "graded":
    "by hand in nbgrader"}`` (``max_score`` None where the notebooks are not here)."""
    return {"max_score": written_max_score(assignment), "graded": GRADED_BY}
