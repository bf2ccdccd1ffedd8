"""preflight.csv goes through the CSV-injection rule like every other export.

The attack: a student account (nbgrader's student id, the folder under
``submitted/``) named like a formula, e.g. ``=HYPERLINK("http://x","y")``,
whose damaged notebook puts that name into ``preflight.csv``, the file the
TA is told to open before exporting. The assertion: the cell reaches the
spreadsheet as text (a leading ``'``), and the row still names the student.
"""
import csv

import nbformat

from autograder.distribute.preflight import REPORT, preflight
from autograder.distribute.release import ASSIGNMENT

FORMULA = '=HYPERLINK("http:x","y")'


def test_a_student_named_like_a_formula_is_text_in_preflight_csv(tmp_path):
    release = tmp_path / "release" / ASSIGNMENT
    release.mkdir(parents=True)
    notebook = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("x = 1")])
    nbformat.write(notebook, release / "02-bones.ipynb")
    submitted = tmp_path / "submitted" / FORMULA / ASSIGNMENT
    submitted.mkdir(parents=True)
    text = (release / "02-bones.ipynb").read_text()
    (submitted / "02-bones.ipynb").write_text(text[:len(text) // 2])   # truncated in transit

    findings = preflight(tmp_path)

    assert [f.student for f in findings] == [FORMULA]
    with open(tmp_path / REPORT, newline="") as file:
        rows = list(csv.DictReader(file))
    assert [row["student"] for row in rows] == ["'" + FORMULA]
