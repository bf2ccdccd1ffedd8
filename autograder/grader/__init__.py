"""The grader: what marks a student's ten functions (and the two bonus steps).

The grading cases (``cases/``), the sandboxed child and the process that runs
it (``sandbox/``, ``runner.py``), what is taken from a submission
(``submission.py``), the three front ends (the CLI ``cli.py``/``grade.py``,
nbgrader ``nbgrader_checks.py``/``course.py``, Gradescope ``gradescope/``), the
student release (``release.py``) and the computed reference outputs
(``golden/``, ``visible.py``). It uses ``autograder.reference`` and
``autograder.course_data``; it never imports ``autograder.lab``.
"""
