"""Parse one message from the sandboxed child without letting it spend the grader's memory.

``json.loads`` builds one object per JSON value before anything can look at
the result (a 60 MB line of ``{},{},...`` is 1.4 GB of dicts), so a line is
checked against the caps of ``protocol`` around its parse: its size
(``check_size``, ``MAX_MESSAGE_BYTES``), an upper bound on its values counted
in C (``count_values``, ``MAX_MESSAGE_VALUES``), then ``json.loads``, then its
nesting depth, walked without recursion (``depth_over``, ``MAX_MESSAGE_DEPTH``).
``parse_message(line)`` does all four; a line over a cap raises
``MessageRefused``, whose text is the feedback the student sees. The time
spent here counts against the case's CPU budget
(``autograder.grader.cpu_meter.CaseMeter``).

Design notes: docs/internals.md, section autograder/grader/sandbox/bounded_json.py.
"""
from __future__ import annotations

import json
import re
from itertools import chain

from .protocol import MAX_MESSAGE_BYTES, MAX_MESSAGE_DEPTH, MAX_MESSAGE_VALUES, decode

BONE_VALUES = 64    # about the values of an honestly encoded Bone: rest_T (16), three
                    # 3-vectors, two indices, a length, and the tags around them
BONE_TAG = b'"__bone__"'
_TYPE = re.compile(rb'\s*\{\s*"type"\s*:\s*"(\w{1,20})"')
_WHAT = {b"result": "the answer", b"error": "the error report",
         b"call": "a call into the grader", b"loaded": "the report of loading"}


class MessageRefused(ValueError):
    """A message from the child over one of the caps; its text is the student's feedback."""


def describe(start: bytes) -> str:
    """What a message is, from its first bytes: "the answer", "a call into the grader", ...

    The child writes the type first (sandbox/child.py; json keeps the order
    of a dict's keys); a forged message can only misname itself.
    """
    found = _TYPE.match(start[:100])
    return _WHAT.get(found.group(1), "a message") if found else "a message"


def _megabytes(size: int) -> str:
    return f"{size / 2**20:.3g} MB"


def check_size(size: int, start: bytes):
    """MessageRefused if a line of at least ``size`` bytes (beginning ``start``) is over the cap."""
    if size > MAX_MESSAGE_BYTES:
        raise MessageRefused(f"{describe(start)} was more than {_megabytes(MAX_MESSAGE_BYTES)}, "
                             f"over the grader's limit of {_megabytes(MAX_MESSAGE_BYTES)} per message")


def count_values(line: bytes) -> int:
    """An upper bound on the values ``line`` decodes to (see the module docstring)."""
    return (1 + line.count(b"[") + line.count(b"{") + line.count(b",")
            + BONE_VALUES * line.count(BONE_TAG))


def depth_over(value, most: int) -> int | None:
    """How deep ``value`` (parsed JSON) nests if deeper than ``most``, else None.

    Level by level, without recursion: ``level`` holds the lists and objects
    at one depth, and each item is looked at once, so the time is in
    proportion to the values, which step 2 bounds.
    """
    level, depth = ([value] if isinstance(value, (list, dict)) else []), 0
    while level:
        depth += 1
        if depth > most:
            return depth
        items = chain.from_iterable(c.values() if type(c) is dict else c for c in level)
        level = [item for item in items if type(item) is list or type(item) is dict]
    return None


def parse_message(line: bytes):
    """``json.loads(line)`` within the caps of ``protocol``; MessageRefused over one.

    Raises ValueError (json's own) for a line that is not JSON.
    """
    check_size(len(line), line)
    values = count_values(line)
    if values > MAX_MESSAGE_VALUES:
        raise MessageRefused(f"{describe(line)} was {_megabytes(len(line))} holding up to {values:,} "
                             f"values, over the grader's limit of {MAX_MESSAGE_VALUES:,} values per "
                             "message")
    try:
        message = json.loads(line)
    except RecursionError:   # deeper than the interpreter's recursion limit
        raise MessageRefused(f"{describe(line)} was nested too deep, over the grader's limit of "
                             f"{MAX_MESSAGE_DEPTH} levels") from None
    depth = depth_over(message, MAX_MESSAGE_DEPTH)
    if depth is not None:
        raise MessageRefused(f"{describe(line)} was nested at least {depth} levels deep, over the "
                             f"grader's limit of {MAX_MESSAGE_DEPTH} levels")
    return message


def decode_answer(message: dict):
    """Decode the values of a result message once, and throw them away.

    The grader calls this while the case's CaseMeter and CPU limit run
    (``runner._receive_answer``), so that decoding counts against the case's
    budget: a message within the caps that is slow to decode fails its case
    on time instead of costing the grader. The case's check decodes the
    message again afterwards (``cases.decode_reply``), which then costs no
    more than this decode, which fitted. A value that cannot be decoded is
    the check's to report.
    """
    probe = message.get("probe")
    if isinstance(probe, dict):
        values = [value for name, found in probe.items() if name != "mutated" and isinstance(found, list)
                  for value in found]
    else:
        values = [message.get("result")]
    for value in values:
        try:
            decode(value)
        except Exception:  # noqa: BLE001 - the check says what is wrong with it
            pass
