"""Shared fixtures.

Tests that need something optional (the course rigs in ../shared) skip with a
reason on a user's machine, and fail instead when CI=true.
"""
import os
from pathlib import Path

import pytest

from autograder.course_data import course_data_path

REPO = Path(__file__).resolve().parents[1]
COURSE_DATA = course_data_path()
IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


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
