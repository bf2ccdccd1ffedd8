"""make course: an nbgrader course folder in one command (the robot uses it for real)."""
import stat
import subprocess
import sys

from autograder.grader.course import autograde_timeout
from conftest import REPO


def test_course_init_makes_a_course_nbgrader_can_run_from(tmp_path):
    root = tmp_path / "course"
    done = subprocess.run([sys.executable, "-m", "autograder", "course", "init", str(root)], cwd=REPO,
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr
    config = (root / "nbgrader_config.py").read_text()
    timeout = int(config.split("c.Execute.timeout = ")[1].split()[0])
    assert timeout >= 120 and timeout % 60 == 0
    for assignment, notebooks in (("workbook", 7), ("bonus", 1)):
        assert len(list((root / "release" / assignment).glob("*.ipynb"))) == notebooks
    assert stat.S_IMODE((root / "exchange").stat().st_mode) & 0o777 == 0o777
    readme = (root / "README.md").read_text()
    for step in ("release_assignment workbook", "collect workbook", "autograde workbook",
                 "generate_feedback workbook", "nbgrader export", "--by-student submitted"):
        assert step in readme
    again = subprocess.run([sys.executable, "-m", "autograder", "course", "init", str(root)], cwd=REPO,
                           capture_output=True, text=True, timeout=300)
    assert again.returncode == 2 and "already a course" in again.stderr


def test_the_timeout_covers_the_slowest_functions_budgets_five_times():
    from autograder.grader.budgets import budgets_for
    from autograder.grader.cases import DEFAULT_SEED
    from kinlib.assignment import ALL_FUNCTION_NAMES
    totals = {}
    for case_id, budget in budgets_for(ALL_FUNCTION_NAMES, DEFAULT_SEED).items():
        totals[case_id.split("/")[0]] = totals.get(case_id.split("/")[0], 0) + budget.seconds
    assert autograde_timeout() >= 5 * max(totals.values()) + 120
