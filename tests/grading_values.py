"""The values that cross the grader's channel, for tests of its encoders and decoders.

``every_case_value()`` yields each case's arguments (as a list) and, where the
case has no callables, the reference's answer to it: what the grader sends a
child and what a served reference sends back.
"""
from autograder import reference
from autograder.grader.cases import DEFAULT_SEED, cases_for
from kinlib.assignment import ALL_FUNCTION_NAMES


def every_case_value():
    for name in ALL_FUNCTION_NAMES:
        for case in cases_for(name, DEFAULT_SEED):
            yield list(case.args)
            if any(callable(a) for a in case.args):
                continue
            try:   # the served references' answers
                yield getattr(reference, name)(*case.args)
            except Exception:  # noqa: BLE001 - a case of a bad input: the reference raises
                continue
