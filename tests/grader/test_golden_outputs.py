"""The reference still gives the committed golden outputs (`make golden` rewrites them)."""
import numpy as np
import pytest

import kinlib

from autograder.grader import golden
from autograder.grader.golden import cases


@pytest.fixture(scope="module")
def expected():
    return golden.load()


def test_golden_file_covers_every_project_rig_and_all_course_rigs(expected):
    names = {key.split("/")[1] for key in expected if key.startswith(("data/", "course/"))}
    assert set(cases.COURSE_RIGS) <= names
    assert set(kinlib.BUNDLED_RIGS) <= names
    assert {"data", "course", "euler"} == {key.split("/")[0] for key in expected}


def test_reference_reproduces_golden_outputs_on_project_rigs(expected):
    got = golden.compute_all(course_data=None)
    subset = {k: v for k, v in expected.items() if not k.startswith("course/")}
    assert golden.compare(subset, got) == []


def test_reference_reproduces_golden_outputs_on_course_rigs(expected, course_data):
    got = {k: v for k, v in golden.compute_all(course_data).items() if k.startswith("course/")}
    subset = {k: v for k, v in expected.items() if k.startswith("course/")}
    assert golden.compare(subset, got) == []


def test_compare_reports_a_changed_value_a_missing_key_and_a_new_key(expected):
    key = next(k for k in expected if k.endswith("/forward_kinematics"))
    changed = dict(expected)
    changed[key] = expected[key] + 1e-9
    del changed[next(k for k in expected if k.endswith("/line_search"))]
    changed["data/new/forward_kinematics"] = np.eye(4)
    problems = golden.compare(expected, changed)
    assert len(problems) == 3
    assert any(key in p and "difference" in p for p in problems)

