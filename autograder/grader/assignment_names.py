"""The names of the workbook's two nbgrader assignments, as the grader and the course use them.

* ``ASSIGNMENT`` = ``"workbook"``: notebooks 01–07, the assignment functions' 100
  points and the written questions;
* ``BONUS_ASSIGNMENT`` = ``"bonus"``: notebook 08, scored apart.

They name the release's folders (``release/workbook/``), the gradebook's
assignments and a submission's folder (``submitted/STUDENT/workbook/``).
The grader reads them (the written questions' points, the bonus part of a
report, the submission times) and ``autograder.distribute`` makes the
course with them; they live here because the grader never imports
``autograder.distribute``.
"""
ASSIGNMENT = "workbook"
BONUS_ASSIGNMENT = "bonus"
