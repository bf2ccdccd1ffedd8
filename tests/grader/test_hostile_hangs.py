"""Hangs: a submission that computes or waits for ever, or makes the grader do so,
costs only the function it is in.

How the submissions are built and what is checked after each: hostile_submissions.py.
"""
from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor

from hostile_submissions import (  # noqa: F401 (fixtures are used by name)
    CPU_HOG, HANG, HANG_GUARD, NEIGHBOUR, QUICK_HANG, assert_cpu_bounded, assert_full,
    assert_zero, calibrated, feedback, grade, hostile, nothing_leaks)


# ---- hangs -------------------------------------------------------------------------

def test_infinite_loop_costs_only_its_function(tmp_path):
    start = time.monotonic()
    report = grade(tmp_path, hostile('''
        def euler_angles_to_transform(xzx):
            while True:
                pass
    '''), ["euler_angles_to_transform", NEIGHBOUR], CPU_HOG)
    assert_cpu_bounded(report, "euler_angles_to_transform", CPU_HOG, start)
    assert_zero(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)
    text = feedback(report, "euler_angles_to_transform")
    assert "used up its CPU budget" in text and "used up 3 s of CPU" in text


def test_sleep_costs_only_its_function(tmp_path):
    start = time.monotonic()
    report = grade(tmp_path, hostile('''
        import time
        def euler_angles_to_transform(xzx):
            time.sleep(1000)
    '''), ["euler_angles_to_transform", NEIGHBOUR], QUICK_HANG)
    assert time.monotonic() - start < 10
    assert_zero(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)
    assert report.not_graded == []   # sleeping is a hang, not a busy machine
    assert "waiting without computing" in feedback(report, "euler_angles_to_transform")


def test_making_the_grader_compute_forever_costs_only_the_case(tmp_path):
    """A reference called with a 1500-bone chain (its Jacobian: minutes of the
    grader's own CPU) is cut at the case's CPU budget: the grader's work counts."""
    start = time.monotonic()
    report = grade(tmp_path, hostile('''
        def euler_angles_to_transform(xzx):
            from kinlib.bone import Bone
            chain = [Bone(parent_index=i - 1, length=1.0) for i in range(1500)]
            return kinematics_jacobian(chain, np.arange(1500))   # the grader's reference runs it
    '''), ["euler_angles_to_transform", NEIGHBOUR], CPU_HOG)
    assert_cpu_bounded(report, "euler_angles_to_transform", CPU_HOG, start)
    assert_zero(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)
    assert "used up its CPU budget" in feedback(report, "euler_angles_to_transform")


def test_a_child_that_stops_reading_cannot_block_the_grader(tmp_path):
    """It asks for a large reference result and never reads the answer.

    Graded in a thread, where the grader cannot use SIGALRM: the deadline of
    the write itself must end the case (in the main thread the alarm would)."""
    pool = ThreadPoolExecutor(1)
    try:
        report = pool.submit(grade, tmp_path, hostile('''
        def euler_angles_to_transform(xzx):
            import time
            from kinlib.bone import Bone
            from grader_child.protocol import encode
            chain = [Bone(parent_index=i - 1, length=1.0) for i in range(3000)]
            _harness("link").channel.send({"type": "call", "id": "reference:forward_kinematics",
                                           "args": encode([chain])})
            time.sleep(1000)   # the grader's answer (about 1 MB) fills the pipe
        '''), ["euler_angles_to_transform", NEIGHBOUR], QUICK_HANG).result(timeout=HANG_GUARD)
    finally:
        pool.shutdown(wait=False)
    assert_zero(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)


def test_calls_bouncing_between_child_and_grader_end(tmp_path):
    """f calls the reference line_search, which calls f, ...: recursion on both sides."""
    report = grade(tmp_path, hostile('''
        def euler_angles_to_transform(xzx):
            def f(z):
                return line_search(f, lambda z: z, z, z, 1.0)
            return f(np.ones(3))
    '''), ["euler_angles_to_transform", NEIGHBOUR], HANG)
    assert_zero(report, "euler_angles_to_transform")
    assert_full(report, NEIGHBOUR)


