"""Moved to ``autograder.distribute.gradescope`` (issue 28): only the old command is kept here.

``python -m autograder.grader.gradescope.build`` was the documented way to
build Gradescope's zip before the packaging left the grader; ``build.py``
here keeps it working for TAs' notes and scripts. Nothing in the grader
imports this package (tests/distribute/test_import_rules.py checks it).
"""
