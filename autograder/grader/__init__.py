"""The grader: what marks a student's ten functions (and the two bonus steps).

The grading cases (``cases/``), the sandboxed child and the process that runs
it (``sandbox/``, ``runner.py``), what is taken from a submission
(``submission.py``), the front ends' marking (the CLI ``cli.py``/``grade.py``,
nbgrader's autograde step ``nbgrader_test_cells.py``/``nbgrader_checks.py``/
``sandbox_kernel.py``, Gradescope's ``results.json`` ``gradescope_tests.py``),
the reports on marks (``summary.py``, ``similarity.py``, ``nbgrader_export.py``)
and the reference's outputs the tests check (``golden/``). What makes, ships
and collects a course (the release, the nbgrader course, Gradescope's zip,
the notebooks' cells, the visible cases) is ``autograder.distribute``, which
may import this package; this package never imports it, nor
``autograder.lab``. It uses ``autograder.reference`` and
``autograder.course_rigs``.
"""
