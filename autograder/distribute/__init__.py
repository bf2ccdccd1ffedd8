"""What makes, ships and collects the workbook: the release, the nbgrader course, Gradescope's zip.

The rule (issue 28): a module belongs here when it **makes, ships or
collects a course**, and in ``autograder.grader`` when it **marks a
submission or reports marks**. What runs while a submission is graded stays
in the grader, whichever front end runs it, nbgrader's autograde included.

Here:

* ``release`` (+ ``release_files/``) — the student release (``make release``);
* ``course`` — ``python -m autograder course init|student-python|preflight``:
  an nbgrader course folder; ``nbgrader_course`` (its config, environment
  and ``run_nbgrader``), ``jupyterhub_course`` (+ ``hub_files/``: the course
  on JupyterHub) and ``preflight`` (repairs collected submissions before
  ``nbgrader autograde``, so none is dropped);
* ``gradescope/`` — building ``autograder.zip`` and its ``setup.sh`` and
  ``run_autograder``, and ``check`` (the zip, run here). Its grading call is
  ``python -m autograder grade``: the grader's;
* ``workbook_cells`` — every nbgrader cell of the workbook's notebooks
  (``notebooks/build.py``);
* ``visible`` — ``kinlib/visible_cases.json``, the cases students check
  themselves with (shipped in ``kinlib``).

Stay in ``autograder.grader`` (they mark, or report marks): the cases, the
sandbox and runner, the CLI's ``grade``/``summary``/``cases``, the nbgrader
autograde step (``nbgrader_test_cells.GraderCases``, which every course's
``nbgrader_config.py`` names, ``nbgrader_checks``, ``sandbox_kernel``), the
nbgrader grade export (``nbgrader_export.WorkbookExport``: marks, in the
columns ``written`` and ``summary`` use), Gradescope's ``results.json`` rows
(``gradescope_tests``), and ``golden/`` (the reference's outputs, checked by
the tests; nothing ships them). So old courses' ``nbgrader_config.py`` keep
working unchanged. ``autograder.grader.gradescope.build`` is a shim for
the old command.

Imports: this package may import ``autograder.grader`` and
``autograder.reference``; the grader never imports this package (the CLI's
``course`` is dispatched by ``autograder/__main__.py``); neither imports
``autograder.lab``; ``kinlib`` imports no ``autograder``
(tests/distribute/test_import_rules.py).
"""
