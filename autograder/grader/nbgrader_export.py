"""nbgrader's export with the grade's two parts apart, for a learning platform.

In the course folder::

    nbgrader export --exporter=autograder.grader.nbgrader_export.WorkbookExport [--to grades.csv]

nbgrader's own CSV exporter writes one score per student and assignment, the
sum of every graded cell: for the workbook the assignment functions' 100 points
and the written questions' points together, where every other front end says
100. ``WorkbookExport`` writes one row per student and assignment with the two
parts apart, under the column names of the CLI's grades.csv and ``summary``'s
lms.csv (``automatic_score``, ``automatic_max_score``, ``written_score``,
``written_max_score``, ``written_to_grade``, ...; ``autograder.grader.written``).
Cells are split by nbgrader's own rule (``written.is_automatic``,
``written.is_by_hand``); ``written_score`` stays empty while any answer is still
to be graded. Every row goes through ``spreadsheet.csv_text``.
Design notes: docs/internals.md, section autograder/grader/nbgrader_export.py.
"""
from __future__ import annotations

from nbgrader.api import Gradebook, MissingEntry
from nbgrader.plugins import ExportPlugin

from .batch import write_atomically
from .spreadsheet import csv_text
from .written import AUTOMATIC_COLUMNS, WRITTEN_COLUMNS, scale_text

HEADER = ["assignment", "student_id", "last_name", "first_name", "email", "submitted",
          *AUTOMATIC_COLUMNS, *WRITTEN_COLUMNS, "written_to_grade", "late_submission_penalty"]


def maximums(assignment) -> tuple[float, float]:
    """``(automatic, written)`` points of an assignment of the gradebook, from its
    notebooks' cells (what ``generate_assignment`` read from the source notebooks)."""
    automatic = written = 0.0
    for notebook in assignment.notebooks:
        for cell in notebook.grade_cells:
            if cell.cell_type == "code":
                automatic += cell.max_score
            else:
                written += cell.max_score
        written += sum(cell.max_score for cell in notebook.task_cells)
    return round(automatic, 6), round(written, 6)


def parts(submission) -> tuple[float, float, int]:
    """``(automatic score, written score, written answers still to grade)`` of a submission."""
    automatic = written = 0.0
    to_grade = 0
    for notebook in submission.notebooks:
        for grade in notebook.grades:
            if grade.cell_type == "code":
                automatic += grade.score
            else:
                written += grade.score
                to_grade += bool(grade.needs_manual_grade)
    return round(automatic, 6), round(written, 6), to_grade


def export_rows(gradebook: Gradebook, assignments=(), students=()) -> list[list]:
    """The export's rows, header first: one per assignment and student (only those of
    ``assignments`` and ``students`` when given)."""
    rows = [HEADER]
    for assignment in gradebook.assignments:
        if assignments and assignment.name not in assignments:
            continue
        automatic_max, written_max = maximums(assignment)
        for student in gradebook.students:
            if students and student.id not in students:
                continue
            row = [assignment.name, student.id, student.last_name or "", student.first_name or "",
                   student.email or ""]
            try:
                submission = gradebook.find_submission(assignment.name, student.id)
            except MissingEntry:
                rows.append(row + ["", "", automatic_max, "", written_max, "", ""])
                continue
            automatic, written, to_grade = parts(submission)
            rows.append(row + [str(submission.timestamp or ""), automatic, automatic_max,
                               "" if to_grade else written, written_max, to_grade,
                               submission.late_submission_penalty or 0.0])
    return rows


def row_text(row: list) -> str:
    """One exported row in the front ends' words, for the log."""
    values = dict(zip(HEADER, row))
    if values["automatic_score"] == "":
        return f"{values['assignment']} {values['student_id']}: no submission"
    written = values["written_score"] if values["written_score"] != "" else None
    text = scale_text(values["automatic_score"], values["automatic_max_score"],
                      values["written_max_score"], written)
    if written is None:
        text += f", {values['written_to_grade']} answer(s) still to grade"
    return f"{values['assignment']} {values['student_id']}: {text}"


class WorkbookExport(ExportPlugin):
    """``nbgrader export --exporter=autograder.grader.nbgrader_export.WorkbookExport``:
    grades.csv (or ``--to FILE``) with the automatic score and the written questions
    apart (see the module's docstring)."""

    def export(self, gradebook: Gradebook) -> None:
        destination = self.to or "grades.csv"
        rows = export_rows(gradebook, [str(a) for a in self.assignment], [str(s) for s in self.student])
        for row in rows[1:]:
            self.log.info("%s", row_text(row))
        write_atomically(destination, csv_text(rows))
        self.log.info("Exported %d rows to %s (automatic and written questions apart)",
                      len(rows) - 1, destination)
