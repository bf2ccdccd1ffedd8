"""A submission that spends its case's CPU time in calls into the grader.

While it serves the child's calls, the grader checks the case's budget at most
every 0.01 s (``autograder/grader/sandbox/limit_checks.py``), no longer on each
message. These tests show that a case whose time goes into served calls (each
one cheap, thousands of them) is still stopped at its budget, and that the
other cases and functions still grade right.
"""
from __future__ import annotations

import math

import pytest

from autograder.grader.sandbox.limit_checks import LimitChecks
from hostile_submissions import NEIGHBOUR, assert_full, cases_of, grade, hostile

FLOOD = '''
_honest_transformed_tips = transformed_tips

def transformed_tips(skeleton, b):
    """One case (the hand's five fingertips) calls the grader's forward_kinematics for
    ever; the others are honest."""
    if len(skeleton) == 20 and [int(i) for i in b] == [3, 7, 11, 15, 19]:
        while True:
            forward_kinematics(skeleton)
    return _honest_transformed_tips(skeleton, b)
'''


@pytest.fixture(scope="module")
def flooded(tmp_path_factory):
    return grade(tmp_path_factory.mktemp("flood"), hostile(FLOOD), ["transformed_tips", NEIGHBOUR])


def test_a_case_that_floods_the_grader_with_calls_is_stopped_at_its_budget(flooded):
    first, *others = cases_of(flooded, "transformed_tips")
    assert first.id == "transformed_tips/hand-rest-fingertips"
    assert not first.passed
    assert "used up its CPU budget" in first.feedback, first.feedback[:300]
    # stopped within a few ticks of the budget (the checks run every 0.01 s), not later
    assert first.budget <= first.cpu_seconds <= first.budget + 0.5, (first.cpu_seconds, first.budget)
    assert others and all(c.passed for c in others), [(c.id, c.feedback[:200]) for c in others if not c.passed]
    assert_full(flooded, NEIGHBOUR)


def test_limit_checks_are_due_the_first_time_and_then_once_per_interval():
    never_again = LimitChecks(every=math.inf)
    assert never_again.due()
    assert not never_again.due()
    always = LimitChecks(every=0.0)
    assert always.due() and always.due()
