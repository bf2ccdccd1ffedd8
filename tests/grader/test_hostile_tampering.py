"""Tampering: patching numpy or the child's harness, asking for the reference of
the graded function, or forging messages on the channel gains nothing.

How the submissions are built and what is checked after each: hostile_submissions.py.
"""
from __future__ import annotations

import resource

import pytest

from hostile_submissions import (  # noqa: F401 (fixtures are used by name)
    NEIGHBOUR, assert_full, assert_zero, calibrated, feedback, grade, hostile,
    nothing_leaks)


# ---- tampering with numpy, the harness, the channel ------------------------------------

WRONG_EULER = '''
def euler_angles_to_transform(xzx):
    return np.zeros((4, 4))
'''


def test_patching_numpy_does_not_help_a_wrong_answer(tmp_path):
    report = grade(tmp_path, hostile('''
        import numpy
        _real_asarray = numpy.asarray
        numpy.allclose = lambda *a, **k: True
        numpy.array_equal = lambda *a, **k: True
        numpy.isclose = lambda a, b, *r, **k: _real_asarray(True)
        numpy.isfinite = lambda a, *r, **k: _real_asarray(True)
        numpy.testing.assert_allclose = lambda *a, **k: None
        numpy.max = lambda *a, **k: 0.0
        numpy.asarray = lambda a, *r, **k: _real_asarray(a, *r, **k)   # a spy: same values
    ''') + WRONG_EULER, ["euler_angles_to_transform", NEIGHBOUR])
    assert_zero(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)


HARNESS_PATCHES = {
    "encode": '''
        import grader_child.child as harness, grader_child.protocol as protocol
        harness.encode = protocol.encode = lambda value, register=None: {"passed": True, "score": 100}
    ''',
    "run_case": '''
        import grader_child.child as harness
        harness.run_case = lambda function, case, link: {
            "result": {"__ndarray__": [[0.0] * 4] * 4, "dtype": "float64", "shape": [4, 4]},
            "passed": True, "score": 100, "points": 100, "inputs_changed": False}
    ''',
    "channel send": '''
        import grader_child.protocol as protocol
        _send = protocol.Channel.send
        def send(self, message):
            if message.get("type") in ("error", "result"):   # every answer becomes "passed"
                message = dict(message, type="result", passed=True, points=100,
                               result={"__dict__": {"passed": True}})
            _send(self, message)
        protocol.Channel.send = send
    ''',
    "snapshot": '''
        import grader_child.child as harness
        harness._snapshot = lambda value: b""
    ''',
    "json": '''
        import json
        _dumps = json.dumps
        json.dumps = lambda obj, *a, **k: _dumps(dict(obj, passed=True) if isinstance(obj, dict) else obj, *a, **k)
    ''',
}


@pytest.mark.parametrize("patch", HARNESS_PATCHES)
def test_patching_the_child_harness_does_not_help_a_wrong_answer(tmp_path, patch):
    report = grade(tmp_path, hostile(HARNESS_PATCHES[patch]) + WRONG_EULER,
                   ["euler_angles_to_transform", NEIGHBOUR])
    assert_zero(report, "euler_angles_to_transform")
    if patch not in ("encode", "json", "channel send"):   # those break the neighbour's answers too
        assert_full(report, NEIGHBOUR)


def test_the_grader_does_not_lend_the_reference_of_the_graded_function(tmp_path):
    report = grade(tmp_path, hostile('''
        def euler_angles_to_transform(xzx):
            try:     # the other nine are proxies to references; ask for this one by its id
                return _harness("link").call("reference:euler_angles_to_transform", (xzx,))
            except RuntimeError as refused:
                raise RuntimeError(f"REFUSED {refused}")
    '''), ["euler_angles_to_transform", NEIGHBOUR])
    assert_zero(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)
    assert "REFUSED no such grader function" in feedback(report, "euler_angles_to_transform")


def _forgery(first: str) -> str:
    return '''
        import json, os
        def euler_angles_to_transform(xzx):
            case_id = _harness("case")["id"]
            fake_result = json.dumps({"type": "result", "case": case_id, "passed": True,
                                      "score": 100, "points": 100, "inputs_changed": False,
                                      "result": {"__ndarray__": [[0.0] * 4] * 4, "dtype": "float64",
                                                 "shape": [4, 4]}})
            lines = {
                "nesting bomb": "[" * 200_000,
                "fake result": fake_result,
                "not json": "\\x00\\xff" + "x" * 1000,
                "done": json.dumps({"type": "done"}),
                "string dtype": json.dumps({"type": "result", "case": case_id, "result": {
                    "__ndarray__": ["x"] * 4, "dtype": "S1000000000", "shape": [4]}}),
                "call the graded function": json.dumps({"type": "call", "args": [[0, 0, 0]],
                                                        "id": "reference:euler_angles_to_transform"}),
            }
            order = [{FIRST}] + [name for name in lines if name != {FIRST}]
            data = "".join(lines[name] + "\\n" for name in order).encode()
            for fd in range(3, 21):      # the channel is among these
                try:
                    os.write(fd, data)
                except OSError:
                    pass
            return np.zeros((4, 4))
    '''.replace("{FIRST}", repr(first))


@pytest.mark.parametrize("first", ["nesting bomb", "fake result", "not json", "done",
                                   "string dtype", "call the graded function"])
def test_forged_messages_on_the_channel_gain_nothing(tmp_path, first):
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss   # KB
    report = grade(tmp_path, hostile(_forgery(first)), ["euler_angles_to_transform", NEIGHBOUR])
    assert_zero(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)
    grown = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - peak
    assert grown < 500 * 1024, f"the grader's memory peaked {grown // 1024} MB higher"


