"""CSV injection through nbgrader's gradebook: ``WorkbookExport`` writes no formula.

The attack: a student's name, email or id in nbgrader's gradebook (from the
class list a TA imports, ``nbgrader db student import``) such as
``=HYPERLINK("http://x","y")`` reaches a cell of the exported grades.csv,
where a spreadsheet runs it. ``WorkbookExport`` writes every row through
``autograder/grader/spreadsheet.py``: the text comes back with a ``'`` in
front, the scores are numbers as before. No notebook runs here: the gradebook
is made with nbgrader's API, as ``generate_assignment`` and ``autograde``
fill it.
"""
import csv
import os
import sys
from pathlib import Path

from nbgrader.api import Gradebook

from autograder.grader.nbgrader_export import HEADER, WorkbookExport
from autograder.grader.spreadsheet import TEXT_MARK
from test_hostile_exports import INJECTIONS

COURSE = "kinematics-workbook"


def _gradebook(path, students):
    """A gradebook with the workbook (one test cell worth 12, one question worth 2) and
    ``students`` ({id: (first, last, email)}), each with a submission: 9 points automatic,
    the question graded by hand 1.5."""
    book = Gradebook(f"sqlite:///{path}", course_id=COURSE)
    book.add_assignment("workbook")
    book.add_notebook("03-forward-kinematics", "workbook")
    book.add_grade_cell("tests-forward_kinematics", "03-forward-kinematics", "workbook",
                        max_score=12, cell_type="code")
    book.add_grade_cell("fk-question", "03-forward-kinematics", "workbook", max_score=2,
                        cell_type="markdown")
    book.add_solution_cell("fk-question", "03-forward-kinematics", "workbook")
    for student, (first, last, email) in students.items():
        book.add_student(student, first_name=first, last_name=last, email=email)
        book.add_submission("workbook", student)
        for grade in book.find_submission("workbook", student).notebooks[0].grades:
            if grade.cell_type == "code":
                grade.auto_score = 9.0
            else:
                grade.manual_score, grade.needs_manual_grade = 1.5, False
    book.db.commit()
    return book


def test_formulas_in_the_gradebooks_names_are_exported_as_text_and_scores_stay_numbers(tmp_path, monkeypatch):
    # nbgrader makes a new gradebook with the alembic command beside this Python
    monkeypatch.setenv("PATH", f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    students = {f"s{k}": (text, text, text) for k, text in enumerate(INJECTIONS)}
    students[INJECTIONS[0]] = ("honest", "student", "honest@example.org")   # the id itself
    with _gradebook(tmp_path / "gradebook.db", students) as book:
        WorkbookExport(to=str(tmp_path / "grades.csv")).export(book)
    rows = list(csv.reader(open(tmp_path / "grades.csv", newline="")))
    assert rows[0] == HEADER
    by_id = {row[1]: dict(zip(HEADER, row)) for row in rows[1:]}
    assert sorted(by_id) == sorted(TEXT_MARK + s if s in INJECTIONS else s for s in students)
    for student, (first, last, email) in students.items():
        row = by_id[TEXT_MARK + student if student in INJECTIONS else student]
        for column, value in (("first_name", first), ("last_name", last), ("email", email)):
            assert row[column] == (TEXT_MARK + value if value in INJECTIONS else value), (column, value)
        # and honest grading is as before: the scores are numbers, the two parts apart
        assert (float(row["automatic_score"]), float(row["automatic_max_score"])) == (9.0, 12.0)
        assert (float(row["written_score"]), float(row["written_max_score"])) == (1.5, 2.0)
        assert row["written_to_grade"] == "0"
