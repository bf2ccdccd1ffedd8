"""The Gradescope front end: ``autograder.zip`` and the two scripts in it.

``python -m autograder.distribute.gradescope.build --out DIR`` (``make gradescope``)
writes ``DIR/autograder.zip``: ``setup.sh`` and ``run_autograder`` at the
root, beside the project's source (``kinlib/``, ``autograder/``, ``data/``,
``pyproject.toml`` and the ``README.md`` it names). On Gradescope the zip is
unpacked into ``/autograder/source``; ``setup.sh`` builds a Python 3.11 venv
with the project installed (and bubblewrap, where apt has it);
``run_autograder`` grades ``/autograder/submission`` with ``python -m
autograder grade`` (the same cases and sandbox as the TA's CLI) and leaves
``/autograder/results/results.json``.
"""
