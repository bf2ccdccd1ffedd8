"""An nbgrader course for the workbook, ready in one command.

    python -m autograder course init DIR [--course-id ID]     (make course DIR=...)

makes DIR a course folder nbgrader can run from:

* ``nbgrader_config.py``: the course id, the gradebook, the exchange in
  ``DIR/exchange`` (open to every user, as nbgrader's exchange must be), and
  an autograde cell timeout derived from the grader's own CPU budgets
  (``autograde_timeout``), so a slow but correct submission is never dropped
  by nbgrader's default 30 s;
* the two assignments, ``workbook`` (notebooks 01–07, 100 points) and
  ``bonus`` (notebook 08), in the gradebook and in ``source/``, generated
  (``release/``) and ready for ``nbgrader release_assignment``;
* ``DIR/README.md``: a term's commands, from release to export.

The workbook's demo cells are quick (the hand's IK scenes are left to the
student's own cell), so autograding runs whole notebooks within the timeout.
"""
from __future__ import annotations

import argparse
import math
import os
import shutil
import sys
from pathlib import Path

from kinlib.assignment import ALL_FUNCTION_NAMES

from .nbgrader_course import course_environment, run_nbgrader, write_course_config
from .release import ASSIGNMENT, BONUS_ASSIGNMENT, REPO

TERM = """# {course_id}: a term with nbgrader

Everything below runs in this folder (`cd {root}`), as the instructor.

1. Students:   `nbgrader db student add alice --last-name=... --first-name=...` (or `nbgrader db student import students.csv`)
2. Release:    `nbgrader release_assignment {workbook}` (and `{bonus}` for the bonus)
   Students fetch it in their own account: `nbgrader fetch_assignment {workbook} --course {course_id}`,
   and hand in the whole folder (notebooks and `my-answers/`): `nbgrader submit {workbook} --course {course_id}`.
   They need the workbook's `kinlib` installed (`pip install` the student release).
3. Collect:    `nbgrader collect {workbook}`
4. Autograde:  `nbgrader autograde {workbook}` (each test cell runs the grader's cases, CPU budgets and
   all; the cell timeout is {timeout} s, from those budgets). The TA's CLI gives the same scores:
   `python -m autograder grade --by-student submitted --out grades` (one row per student).
5. Grade the questions by hand: `nbgrader formgrade` (or the Formgrader in JupyterLab).
6. Feedback:   `nbgrader generate_feedback {workbook}`, then `nbgrader release_feedback {workbook}`.
7. Export:     `nbgrader export` (grades.csv), and `python -m autograder summary grades` for the class.

The exchange is `{exchange}`: it must be readable and writable by every student's account.
"""


def autograde_timeout(seed: int | None = None) -> int:
    """Seconds for nbgrader's per-cell timeout: the largest sum of one function's case
    budgets (CPU seconds, measured here), five times over for a busy machine, plus two
    minutes for the kernel's own calibration and start-up; a whole number of minutes."""
    from .budgets import budgets_for
    from .cases import DEFAULT_SEED
    budgets = budgets_for(ALL_FUNCTION_NAMES, DEFAULT_SEED if seed is None else seed)
    per_function = {}
    for case_id, budget in budgets.items():
        function = case_id.split("/", 1)[0]
        per_function[function] = per_function.get(function, 0.0) + budget.seconds
    return 60 * math.ceil((120 + 5 * max(per_function.values())) / 60)


def init_course(root, course_id: str = "kinematics-workbook", timeout: int | None = None) -> Path:
    """Make ``root`` an nbgrader course for the workbook (see the module's docstring)."""
    root = Path(root)
    if (root / "nbgrader_config.py").exists():
        raise FileExistsError(f"{root}: already a course (nbgrader_config.py is there)")
    root.mkdir(parents=True, exist_ok=True)
    timeout = autograde_timeout() if timeout is None else int(timeout)
    write_course_config(root, course_id, timeout=timeout)
    exchange = root / "exchange"
    os.chmod(exchange, 0o777 | 0o1000)   # every student writes their submissions there (sticky)
    env = course_environment(root)
    for assignment, folder in ((ASSIGNMENT, "source"), (BONUS_ASSIGNMENT, "bonus")):
        target = root / "source" / assignment
        target.mkdir(parents=True)
        for notebook in sorted((REPO / "notebooks" / folder).glob("*.ipynb")):
            shutil.copy(notebook, target / notebook.name)
        run_nbgrader(["db", "assignment", "add", assignment], root, env)
        run_nbgrader(["generate_assignment", assignment, "--force"], root, env)
    (root / "README.md").write_text(TERM.format(course_id=course_id, root=root, workbook=ASSIGNMENT,
                                                bonus=BONUS_ASSIGNMENT, timeout=timeout,
                                                exchange=exchange))
    return root


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m autograder course", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    init = commands.add_parser("init", help="make DIR an nbgrader course for the workbook")
    init.add_argument("dir", metavar="DIR", type=Path)
    init.add_argument("--course-id", default="kinematics-workbook")
    init.add_argument("--timeout", type=int, default=None,
                      help="autograde cell timeout in seconds (default: from the grader's budgets)")
    args = parser.parse_args(argv)
    try:
        root = init_course(args.dir, args.course_id, args.timeout)
    except (FileExistsError, RuntimeError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    print(f"course ready in {root}; see {root / 'README.md'} for the term's commands")
    return 0
