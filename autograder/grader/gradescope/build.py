"""The old command for Gradescope's zip, kept so TAs' notes and scripts still work.

    python -m autograder.grader.gradescope.build --out DIR   (now: python -m autograder.distribute.gradescope.build)

The zip is built by ``autograder.distribute.gradescope.build`` (issue 28 moved
the packaging out of the grader); this runs it with the same arguments.
"""
import sys

if __name__ == "__main__":
    from autograder.distribute.gradescope.build import main
    sys.exit(main())
