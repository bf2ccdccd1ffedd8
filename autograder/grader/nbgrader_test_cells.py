"""The grader's call, put into each test cell by ``nbgrader autograde`` (not by the release).

Why not a ``### BEGIN HIDDEN TESTS`` part
-----------------------------------------
nbgrader 0.9's ``generate_assignment`` runs ``ComputeChecksums`` and
``SaveCells`` *before* ``ClearHiddenTests``: the gradebook keeps the checksum
of a test cell with its hidden part, and the student's copy (hidden part
gone) never matches it. At autograde ``OverwriteCells`` then logged
"Attribute 'checksum' for cell tests-NAME has changed!" for every test cell
of every submission, untouched ones too, and put the hidden part back that
way. (The checksum cannot just be taken after the clearing: ``OverwriteCells``
restores a cell only when its checksum differs, so the hidden part would never
come back.)

So a test cell is the same in the source notebooks, the release and the
submission (``workbook_cells.test_cell_source``)::

    # forward_kinematics: the grader's cases (12 points)
    from kinlib.hidden_checks import hidden_checks
    hidden_checks("forward_kinematics", forward_kinematics)

and nbgrader's checksum of it matches an untouched copy. A cell the student
edited still differs: ``OverwriteCells`` warns and restores the source's
cell, as for any read-only cell. Only then, in autograde's second pass,
``GraderCases`` (this module; before ``Execute``) replaces each test cell's
source with the grader's call (``autograde_source``)::

    # forward_kinematics: the grader's cases (12 points)
    import importlib
    importlib.import_module("autograder.grader.nbgrader_checks").points("forward_kinematics", forward_kinematics)

which runs the cases in the autograde kernel (``nbgrader_checks``). The
release names no grader module (``release.MARKERS``), as before.

Where the course's ``nbgrader_config.py`` lacks ``GraderCases`` (a course
made before it, or by hand), ``kinlib.hidden_checks`` raises while nbgrader
autogrades: every test cell scores 0 saying so, never the full points nbgrader
gives a cell that prints nothing.

``config_lines()`` is what ``nbgrader_course.write_course_config`` (and so
``course init``) writes: nbgrader 0.9.6's ``Autograde.autograde_preprocessors``
with ``GraderCases`` first (``AUTOGRADE_PREPROCESSORS``; a test checks that
the rest is nbgrader's own list, so an nbgrader that changes it is noticed).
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
