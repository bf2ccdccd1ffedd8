"""The child's side of served calls (``sandbox/child.py``): which id a callable crosses as.

A proxy of the grader's own function (the energy ``f`` of a projected
gradient descent case, say) that the submission passes on to a served
function crosses as the grader's id, so that the grader calls its function
where it lives instead of through the child; anything else the child
passes is its own ``child:N``, called back in the child. The grader already
takes its own ids from the child as its own functions, so a forged one
gains nothing new (``runner._serve_call``: ``child_callable``).
"""
import json
import os

from autograder.grader.sandbox.child import Link, Remote
from autograder.grader.sandbox.fast_encode import encode
from autograder.grader.sandbox.protocol import Channel


def _link():
    """A Link on two pipes, and the grader's ends: (what it reads, where it writes)."""
    child_reads, grader_writes = os.pipe()
    grader_reads, child_writes = os.pipe()
    return Link(Channel(child_reads, child_writes)), (grader_reads, grader_writes)


def test_a_proxy_of_the_grader_crosses_as_the_grader_id():
    link, _ = _link()
    f = Remote(link, "case:0")
    assert encode([f], link.register) == [{"__callable__": "case:0"}]
    assert link.local == {}   # nothing of the child's for the grader to call back


def test_the_submission_s_own_callables_cross_as_child_ids():
    link, _ = _link()
    other_link, _ = _link()
    own = [lambda z: 0.0, Remote(other_link, "case:0")]   # a wrapper; a proxy of another link
    assert encode(own, link.register) == [{"__callable__": "child:0"}, {"__callable__": "child:1"}]
    assert list(link.local.values()) == own


def test_a_served_call_with_a_proxy_argument_sends_the_grader_id():
    link, (grader_reads, grader_writes) = _link()
    f = Remote(link, "case:0")
    os.write(grader_writes, json.dumps({"type": "return", "value": 0.5}).encode() + b"\n")
    assert Remote(link, "reference:line_search")(f, 1.0) == 0.5
    sent = json.loads(os.read(grader_reads, 1 << 16))
    assert sent == {"type": "call", "id": "reference:line_search",
                    "args": [{"__callable__": "case:0"}, 1.0]}
