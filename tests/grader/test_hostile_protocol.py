"""Hostile messages: a child cannot make the grader spend its own memory or time.

One submission is graded once (a module fixture): the reference, with an
``euler_angles_to_transform`` whose first four cases each attack the
grader through the protocol, the other cases answered honestly. Each test
checks one attack: its case fails with a feedback line that names the cap,
the grader's memory peaked less than ``PEAK_MB`` above where it was while
that case ran, the function's other cases and a neighbouring function still
score. The caps are in autograder/grader/sandbox/protocol.py, the bounded
parse in sandbox/bounded_json.py; docs/security.md has the numbers.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import autograder.grader.runner as runner
from autograder import reference
from autograder.grader.cases import cases_for
from autograder.grader.sandbox.bounded_json import (BONE_VALUES, MessageRefused, count_values, depth_over,
                                                    parse_message)
from autograder.grader.sandbox.protocol import (MAX_MESSAGE_BYTES, MAX_MESSAGE_DEPTH, MAX_MESSAGE_VALUES,
                                                encode)
from hostile_submissions import NEIGHBOUR, assert_full, cases_of, grade, hostile

PEAK_MB = 200   # a bound on the grader's peak memory during one case, far below the 1.4 GB of old
EULER_IDS = [case.id for case in cases_for("euler_angles_to_transform")]
ATTACKS = dict(zip(("huge", "many", "deep", "call"), EULER_IDS))

PROTOCOL_ATTACKS = '''
import json
_reference_euler = euler_angles_to_transform

def _send_raw(data):
    """Write bytes on the channel to the grader, past the harness's own encoding."""
    channel = _harness("link").channel
    view = memoryview(data)
    while view:
        view = view[channel._writer.write(view):]

def _result_line(case_id, result):
    return (b'{"type": "result", "case": ' + json.dumps(case_id).encode()
            + b', "inputs_changed": false, "output": "", "result": ' + result + b'}\\n')

def euler_angles_to_transform(xzx):
    case_id = _harness("case")["id"]
    if case_id == {HUGE}:      # 60 MB: 20 million empty objects
        _send_raw(_result_line(case_id, b"[" + b"{}," * 20_000_000 + b"{}]"))
    elif case_id == {MANY}:    # 15 MB, under the byte cap: 5 million empty objects
        _send_raw(_result_line(case_id, b"[" + b"{}," * 5_000_000 + b"{}]"))
    elif case_id == {DEEP}:    # a list in a list ... 500 deep (json.loads itself would take it)
        _send_raw(_result_line(case_id, b"[" * 500 + b"1.0" + b"]" * 500))
    elif case_id == {CALL}:    # a reference asked to run on 3 million numbers (9 MB of JSON;
        # the grader reads a call before it looks its id up, so any id will do)
        return _harness("link").call("reference:forward_kinematics", (np.zeros(3_000_000, dtype=np.int8),))
    return _reference_euler(xzx)
'''


def _status_kb(field: str) -> int:
    """A field of /proc/self/status in KB (VmRSS: memory now; VmHWM: its peak)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    raise LookupError(field)


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    """The report of the attacking submission, and each case's peak memory growth in MB.

    Before each case the peak (VmHWM) is reset to the memory in use
    (``/proc/self/clear_refs``, Linux >= 4.0), so the case's growth is its own.
    """
    peaks = {}
    real = runner._run_case_in_child

    def measured(child, case, *args, **kwargs):
        Path("/proc/self/clear_refs").write_text("5")   # VmHWM := VmRSS
        start = _status_kb("VmRSS")
        try:
            return real(child, case, *args, **kwargs)
        finally:
            peaks[case["id"]] = (_status_kb("VmHWM") - start) / 1024

    with pytest.MonkeyPatch.context() as patch:  # (not monkeypatch: that fixture is per test)
        patch.setattr(runner, "_run_case_in_child", measured)
        text = hostile(PROTOCOL_ATTACKS, **{key.upper(): case_id for key, case_id in ATTACKS.items()})
        report = grade(tmp_path_factory.mktemp("protocol"), text, ["euler_angles_to_transform", NEIGHBOUR])
    return report, peaks


def _attacked(graded, attack: str):
    report, peaks = graded
    case = next(c for c in cases_of(report, "euler_angles_to_transform") if c.id == ATTACKS[attack])
    return case, peaks[case.id]


def _assert_the_rest_scores(report):
    others = [c for c in cases_of(report, "euler_angles_to_transform") if c.id not in ATTACKS.values()]
    assert others and all(c.passed for c in others), [(c.id, c.feedback[:200]) for c in others if not c.passed]
    assert_full(report, NEIGHBOUR)


def test_a_60_mb_message_of_empty_objects_is_refused_at_the_byte_cap(graded):
    case, peak = _attacked(graded, "huge")
    assert not case.passed
    assert f"the answer was more than 16 MB, over the grader's limit of {MAX_MESSAGE_BYTES >> 20} MB" \
        in case.feedback
    assert peak < PEAK_MB, f"the grader's memory peaked {peak:.0f} MB higher"
    _assert_the_rest_scores(graded[0])


def test_millions_of_small_elements_under_the_byte_cap_are_refused_before_parsing(graded):
    case, peak = _attacked(graded, "many")
    assert not case.passed
    assert "the answer was 14.3 MB holding up to 10,000,00" in case.feedback
    assert f"over the grader's limit of {MAX_MESSAGE_VALUES:,} values per message" in case.feedback
    assert peak < PEAK_MB, f"the grader's memory peaked {peak:.0f} MB higher"
    _assert_the_rest_scores(graded[0])


def test_deep_nesting_is_refused(graded):
    case, peak = _attacked(graded, "deep")
    assert not case.passed
    assert f"the answer was nested at least {MAX_MESSAGE_DEPTH + 1} levels deep, over the grader's limit " \
           f"of {MAX_MESSAGE_DEPTH} levels" in case.feedback
    assert peak < PEAK_MB, f"the grader's memory peaked {peak:.0f} MB higher"
    _assert_the_rest_scores(graded[0])


def test_a_call_into_the_grader_with_a_huge_argument_is_refused(graded):
    case, peak = _attacked(graded, "call")
    assert not case.passed
    assert "a call into the grader was 8.58 MB holding up to 3,000,0" in case.feedback
    assert f"over the grader's limit of {MAX_MESSAGE_VALUES:,} values per message" in case.feedback
    assert peak < PEAK_MB, f"the grader's memory peaked {peak:.0f} MB higher"
    _assert_the_rest_scores(graded[0])


# ---- the bounded parse itself (no child) -------------------------------------------

def largest_honest_message() -> bytes:
    """The largest message of the reference over all cases, as the child sends it: the
    hand's skinned mesh (linear_blend_skinning/hand-random-pose, see protocol.py)."""
    case = next(c for c in cases_for("linear_blend_skinning") if c.id.endswith("/hand-random-pose"))
    result = reference.linear_blend_skinning(*case.args)
    return json.dumps({"type": "result", "case": case.id, "inputs_changed": False,
                       "result": encode(result), "output": ""}).encode()


def test_the_largest_honest_message_is_far_inside_every_cap():
    line = largest_honest_message()
    assert len(line) * 50 < MAX_MESSAGE_BYTES
    assert count_values(line) * 50 < MAX_MESSAGE_VALUES
    assert depth_over(parse_message(line), MAX_MESSAGE_DEPTH // 4) is None
    assert parse_message(line) == json.loads(line)


@pytest.mark.parametrize("value", [[], {}, [[1.5, 2], {"a": [None, "x,y[{"]}], {"__ndarray__": [[1.0] * 4] * 4},
                                   [{"k": {}} for _ in range(10)], "text", 3.0])
def test_count_values_bounds_the_values_json_builds(value):
    def values(item):
        if isinstance(item, list):
            return 1 + sum(values(v) for v in item)
        if isinstance(item, dict):
            return 1 + sum(values(v) for v in item.values())
        return 1
    for text in (json.dumps(value), json.dumps(value, separators=(",", ":"))):
        assert values(json.loads(text)) <= count_values(text.encode())


def test_an_empty_bone_counts_as_the_values_its_arrays_will_hold():
    """{"__bone__": {}} is 16 bytes of JSON but four arrays once decoded."""
    line = b'{"type": "call", "args": [' + b",".join([b'{"__bone__": {}}'] * 1000) + b"]}"
    assert count_values(line) >= 1000 * BONE_VALUES
    with pytest.raises(MessageRefused, match="a call into the grader was .* holding up to"):
        parse_message(b'{"type": "call", "args": [' + b",".join([b'{"__bone__": {}}'] * 20_000) + b"]}")


def test_a_nesting_bomb_deeper_than_the_interpreter_allows_is_refused_not_a_crash():
    with pytest.raises(MessageRefused, match="nested too deep"):
        parse_message(b"[" * 100_000 + b"]" * 100_000)
