"""autograder: what TAs keep. Never part of a student release.

``grader/``  marks submissions (cases, sandbox, runner, CLI, nbgrader, Gradescope, release);
``lab/``     the lecturer's IK solvers, fast paths and lecture page;
``reference/`` and ``course_data.py``: what both use. The grader never imports the lab.
``python -m autograder ...`` runs ``autograder.grader.cli``.
"""
