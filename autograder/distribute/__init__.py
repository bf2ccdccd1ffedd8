"""What makes, ships and collects the workbook: the release, the nbgrader course, Gradescope's zip.

A module belongs here when it makes, ships or collects a course, and in
``autograder.grader`` when it marks a submission or reports marks (whatever
runs while a submission is graded, nbgrader's autograde included).

* ``release`` (+ ``release_files/``): the student release (``make release``);
* ``course``, ``nbgrader_course``, ``jupyterhub_course`` (+ ``hub_files/``) and
  ``preflight``: ``python -m autograder course init|student-python|preflight``;
* ``gradescope/``: ``autograder.zip``, its ``setup.sh`` and ``run_autograder``,
  and ``check`` (the zip, run here);
* ``workbook_cells``: every nbgrader cell of the notebooks (``notebooks/build.py``);
* ``visible``: ``kinlib/visible_cases.json``, the cases students check themselves with.

Imports: this package may import ``autograder.grader`` and ``autograder.reference``;
the grader never imports it; neither imports ``autograder.lab``; ``kinlib``
imports no ``autograder`` (tests/distribute/test_import_rules.py).

Design notes: docs/internals.md, section autograder/distribute/__init__.py.
"""
