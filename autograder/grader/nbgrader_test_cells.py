"""The grader's call, put into each test cell by ``nbgrader autograde`` (not by the release).

A test cell is the same in the source notebooks, the release and the submission
(``workbook_cells.test_cell_source``)::

    # forward_kinematics: the grader's cases (12 points)
    from kinlib.hidden_checks import hidden_checks
    hidden_checks("forward_kinematics", forward_kinematics)

so nbgrader's checksum of it matches an untouched copy. In autograde's second
pass ``GraderCases`` (a preprocessor before ``Execute``) replaces each test
cell's source with ``autograde_source(name)``, which calls
``autograder.grader.nbgrader_checks.points``. ``config_lines()`` is what
``autograder.distribute.nbgrader_course.write_course_config`` writes into a
course's ``nbgrader_config.py``: nbgrader 0.9.6's autograde preprocessors with
``GraderCases`` first (``AUTOGRADE_PREPROCESSORS``). Without it,
``kinlib.hidden_checks`` raises while nbgrader autogrades: every test cell scores 0.
Design notes: docs/internals.md, section autograder/grader/nbgrader_test_cells.py.
"""
from __future__ import annotations

from nbgrader.preprocessors import NbGraderPreprocessor

from kinlib.assignment import ALL_FUNCTION_NAMES

GRADER_CASES = "autograder.grader.nbgrader_test_cells.GraderCases"
# nbgrader 0.9.6's Autograde.autograde_preprocessors, after GraderCases
NBGRADER_AUTOGRADE_PREPROCESSORS = (
    "nbgrader.preprocessors.Execute",
    "nbgrader.preprocessors.IgnorePattern",
    "nbconvert.preprocessors.ClearMetadataPreprocessor",
    "nbgrader.preprocessors.LimitOutput",
    "nbgrader.preprocessors.SaveAutoGrades",
    "nbgrader.preprocessors.AssignLatePenalties",
    "nbgrader.preprocessors.CheckCellMetadata",
)
AUTOGRADE_PREPROCESSORS = (GRADER_CASES, *NBGRADER_AUTOGRADE_PREPROCESSORS)
TEST_CELL_PREFIXES = ("tests-", "bonus-")


def function_of(cell) -> str | None:
    """The assignment function whose test cell ``cell`` is (grade id ``tests-NAME`` or
    ``bonus-NAME``, an autograded code cell), or None."""
    nbgrader = cell.get("metadata", {}).get("nbgrader", {})
    grade_id = nbgrader.get("grade_id", "")
    if cell.get("cell_type") != "code" or not nbgrader.get("grade"):
        return None
    for prefix in TEST_CELL_PREFIXES:
        if grade_id.startswith(prefix) and grade_id[len(prefix):] in ALL_FUNCTION_NAMES:
            return grade_id[len(prefix):]
    return None


def autograde_source(name: str, header: str = "") -> str:
    """What the test cell of ``name`` runs under ``nbgrader autograde``: ``header``
    (the cell's comment line) and the call of ``nbgrader_checks.points``."""
    call = ("import importlib\n"
            f'importlib.import_module("autograder.grader.nbgrader_checks").points("{name}", {name})')
    return f"{header}\n{call}" if header else call


class GraderCases(NbGraderPreprocessor):
    """Autograde's preprocessor: each test cell's source becomes ``autograde_source``.

    It runs after ``OverwriteCells`` (which restored any test cell a student
    edited, with its warning) and before ``Execute``; the autograded notebook,
    and so the student's feedback, shows the call that graded the cell.
    """

    def preprocess_cell(self, cell, resources, cell_index):
        name = function_of(cell)
        if name is not None:
            first = cell.source.splitlines()[0] if cell.source else ""
            cell.source = autograde_source(name, first if first.startswith("#") else "")
        return cell, resources


def config_lines() -> str:
    """The lines of a course's ``nbgrader_config.py`` that put ``GraderCases`` into autograde."""
    listed = "".join(f"    {name!r},\n" for name in AUTOGRADE_PREPROCESSORS)
    return ("# the grader's call goes into each test cell at autograde, not into the release\n"
            "# (autograder.grader.nbgrader_test_cells): nbgrader's own list, GraderCases first\n"
            f"c.Autograde.autograde_preprocessors = [\n{listed}]\n")
