"""Shared fixtures.

Tests that need something optional (the course rigs in ../shared) skip with a
reason on a user's machine, and fail instead when CI=true.
"""
import os
import subprocess
import sys
from pathlib import Path

import pytest

from autograder.course_rigs import course_data_path

REPO = Path(__file__).resolve().parents[1]
COURSE_DATA = course_data_path()
IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


# The grader refuses to grade without a working bubblewrap unless asked for
# limits-only grading (autograder/grader/sandbox_check.py). On a user's machine
# without it, the tests that grade ask, as a TA would have to, and the header
# says so; in CI bubblewrap is mandatory and nothing is asked. Tests of the
# refusal itself clear KIN_SANDBOX.
SANDBOX_OPT_IN = None
if not IN_CI and "KIN_SANDBOX" not in os.environ:
    from autograder.grader import sandbox_check

    if not sandbox_check.probe().works:
        os.environ["KIN_SANDBOX"] = SANDBOX_OPT_IN = sandbox_check.LIMITS_ONLY


def pytest_report_header(config):
    if SANDBOX_OPT_IN:
        return ("grading: bubblewrap does not work here, so these tests grade with KIN_SANDBOX="
                "limits-only (resource limits only); the bubblewrap tests skip")
    return f"grading: KIN_SANDBOX={os.environ.get('KIN_SANDBOX', '(unset: bubblewrap)')}"


def require(condition: bool, reason: str):
    """Skip (on a user's machine) or fail (in CI) when ``condition`` is false."""
    if not condition:
        if IN_CI:
            pytest.fail(f"mandatory in CI: {reason}")
        pytest.skip(reason)


@pytest.fixture(scope="session")
def course_data() -> Path:
    """Folder with the course's rigs (robot-arm, ikea-lamp, chimpanzee-hand)."""
    require((COURSE_DATA / "robot-arm.json").is_file(),
            f"course rigs not found in {COURSE_DATA} (set KINLIB_COURSE_DATA)")
    return COURSE_DATA


@pytest.fixture
def with_reference():
    """The reference solution plugged into kinlib's views for the test (kinlib.workbook.use)."""
    from autograder import reference
    from kinlib import workbook

    workbook.forget()
    workbook.use(reference)
    yield
    workbook.forget()


@pytest.fixture(scope="module")
def gradescope_zip(tmp_path_factory) -> Path:
    """build/autograder.zip as a TA builds it, without the course rigs (so that
    it grades the same cases wherever the tests run)."""
    out = tmp_path_factory.mktemp("gradescope-build")
    done = subprocess.run([sys.executable, "-m", "autograder.distribute.gradescope.build", "--out", str(out),
                           "--without-course-data"], cwd=REPO, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "autograder.zip" in done.stdout and "course rigs: not bundled" in done.stdout
    return out / "autograder.zip"
