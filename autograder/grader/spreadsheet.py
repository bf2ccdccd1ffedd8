"""CSV files a TA opens in a spreadsheet: no cell of them runs as a formula.

Every CSV file the grader writes goes through ``csv_text``, so the rule is
stated once, here:

* grades.csv of ``python -m autograder grade`` (``cli``);
* ``summary``'s lms.csv, lms-canvas.csv and lms-moodle.csv (``summary``);
* similarity.csv (``similarity``);
* grades.csv of nbgrader's export with the workbook's exporter, ``nbgrader
  export --exporter=autograder.grader.nbgrader_export.WorkbookExport``
  (``nbgrader_export``);
* ``course preflight``'s preflight.csv (``preflight``).

The attack (OWASP "CSV injection"): a text that reaches a cell — a roster's
name or section, a student's folder name — such as ``=HYPERLINK("http://x","y")``,
``+cmd|' /C calc'!A0`` or ``@SUM(1)`` is a formula to Excel, LibreOffice and
Google Sheets, which run it when the file is opened (a link that sends the
sheet away, a command on old Excel).

The rule: a **text** cell whose first character is one of ``FORMULA_STARTS``
(``=``, ``+``, ``-``, ``@``, tab and carriage return, as OWASP lists them;
line feed and NUL too) is written with a ``'`` in front, which the
spreadsheet reads as "this is text" and does not show. Any other text is
written as it is. A **number** (int or float: a score, days late) is
written as a number, never changed: scores stay numbers a spreadsheet can
add up (a ``-0.0`` or a negative number is a number, not a formula). A cell
that is neither is written as its ``str``, as text.

Reading such a file back with the csv module gives the ``'`` too: a program
that imports it takes the text after it.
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
