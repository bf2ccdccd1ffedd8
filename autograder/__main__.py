"""``python -m autograder COMMAND``: the TA's commands.

``course ...`` makes and runs an nbgrader course (``autograder.distribute.course``);
every other command (``grade``, ``summary``, ``cases``, ``--help``) is the
grader's (``autograder.grader.cli``). The dispatch is here, at the top, because
the grader never imports ``autograder.distribute``; the course module is
imported only for ``course``: it brings nbformat and its schema validator (over
a CPU second), which grading never needs.
"""
import sys

if sys.argv[1:2] == ["course"]:
    from .distribute.course import main as course_main
    sys.exit(course_main(sys.argv[2:]))

from .grader.cli import main  # noqa: E402 - the course dispatch comes first

sys.exit(main())
