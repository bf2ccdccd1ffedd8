"""autograder: what TAs keep. Never part of a student release.

``grader/``      marks submissions (cases, sandbox, runner, the CLI, nbgrader's autograde step,
                 Gradescope's results.json);
``distribute/``  makes, ships and collects a course (the release, the nbgrader course,
                 Gradescope's zip, the notebooks' cells, the visible cases);
``lab/``         the lecturer's IK solvers, fast paths and lecture page;
``reference/`` and ``course_rigs.py``: what all use. The grader never imports the lab
nor distribute. ``python -m autograder ...`` runs ``autograder/__main__.py``.
"""
