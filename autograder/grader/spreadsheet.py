"""CSV files a TA opens in a spreadsheet: no cell of them runs as a formula.

Every CSV file the grader writes (grades.csv, summary's lms*.csv,
similarity.csv, nbgrader's export, preflight.csv) goes through ``csv_text``.
The attack is OWASP's "CSV injection": a text cell such as
``=HYPERLINK("http://x","y")`` runs as a formula when the file is opened.
The rule: a **text** cell whose first character is one of ``FORMULA_STARTS``
is written with a ``'`` in front; any other text as it is. A **number** (int
or float) is written as a number, never changed (``-0.0`` is a number). Any
other cell is written as its ``str``, as text. Reading the file back with the
csv module gives the ``'`` too.
Design notes: docs/internals.md, section autograder/grader/spreadsheet.py.
"""
from __future__ import annotations

import csv
import io
from numbers import Real

FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r", "\n", "\0")
TEXT_MARK = "'"


def safe_cell(value):
    """``value`` as a cell that cannot run as a formula (see the module's docstring)."""
    if isinstance(value, Real) and not isinstance(value, bool):
        return value
    text = str(value)
    return TEXT_MARK + text if text.startswith(FORMULA_STARTS) else text


def csv_text(rows) -> str:
    """The CSV text of ``rows`` (header first), every cell through ``safe_cell``."""
    text = io.StringIO()
    writer = csv.writer(text)
    for row in rows:
        writer.writerow([safe_cell(value) for value in row])
    return text.getvalue()
