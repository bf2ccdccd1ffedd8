"""The checks of what NativeIK hands to ik_solve.c, and the messages of its statuses.

ik_solve.c trusts its arrays' sizes, so everything it is given is checked
twice: here, with messages that name the argument or the bone's field
(``skeleton_arrays``, ``check_options``, ``numbers``), and again in the C,
whose negative statuses ``status_error`` turns into a ValueError. The arrays
a NativeIK keeps are read-only copies (``read_only``). Limits of ``±inf``
mean none; +inf below, -inf above, NaN or lower > upper are refused. Caps:
``MAX_ITERATIONS``, ``MAX_STARTS``, ``MAX_RECORDED``, ``MAX_RECORDED_ANGLES``,
ik_solve.c's MAX_WORKSPACE_DOUBLES, and ``time_limit`` (``TIME_LIMIT``).
Design notes: docs/internals.md, section autograder/lab/native/checks.py.
"""
from __future__ import annotations

import math
import operator

import numpy as np

from kinlib import topological_order

MAX_ITERATIONS = 100_000
MAX_STARTS = 1_000
MAX_RECORDED = 1_000_000              # energies (and times) kept per solve: 16 MB
MAX_RECORDED_ANGLES = 25_000_000      # record_iterates: 200 MB
MAX_WORKSPACE_DOUBLES = 1 << 25       # as in ik_solve.c
STALL_WINDOW_MAX = 32                 # as in ik_solve.c
TIME_LIMIT = 10.0
"""Seconds one solve may take by default (the lecture page's take milliseconds)."""

# ik_solve.c's statuses (its enum) and info[INFO_FAULT]'s meaning for each
SOLVED, STOPPED_AT_TIME_LIMIT, INTERRUPTED = 0, 1, 2
_STATUS_MESSAGES = {
    -2: "stall_window is not in 0..32",
    -3: "targets must be finite numbers (targets[{fault}] is not)",
    -4: "start {fault} is not finite angles",
    -5: "ik_solve refused a count, size or pointer it was given",
    -6: "the bone order is not a permutation of the bones (at position {fault})",
    -7: "bone {fault}'s parent is neither -1 nor a bone before it in the order",
    -8: "effector {fault} is not a bone index",
    -9: "bone {fault}'s rest_T or length is not finite",
    -10: "joint limit {fault} (bone {bone}, angle {angle}) is NaN, lower > upper, +inf below or -inf above",
    -11: "the energy at start {fault} is not finite: the targets or the rig are too large for doubles",
}


def read_only(array) -> np.ndarray:
    """``array`` as a C-contiguous copy that refuses writes (``flags.writeable`` False)."""
    copy = np.array(array, order="C", copy=True)
    copy.flags.writeable = False
    return copy


def skeleton_arrays(skeleton, effectors) -> dict:
    """The arrays ik_solve.c reads for ``skeleton`` and ``effectors``, checked, read-only.

    Parameters
    ----------
    skeleton : list of m kinlib.Bone (m >= 1)
    effectors : (k,) array_like of int, k >= 1, bone indices

    Returns
    -------
    dict with order, parent, effectors (intc), rest (m, 4, 4), length (m,),
    lower, upper (3m,) (float), each a read-only copy.

    Raises
    ------
    ValueError
        (``kinlib.RigError`` for parent indices) naming the argument, e.g.
        ``NativeIK: skeleton[3].rest_T is not finite``.
    """
    if not isinstance(skeleton, (list, tuple)) or not skeleton:
        raise ValueError(f"NativeIK: skeleton must be a non-empty list of Bones, got {type(skeleton).__name__}"
                         f"{' (empty)' if isinstance(skeleton, (list, tuple)) else ''}")
    m = len(skeleton)
    chosen = np.asarray(effectors).reshape(-1)
    if not chosen.size:
        raise ValueError("NativeIK: effectors is empty: give at least one bone")
    if chosen.dtype.kind not in "iu":
        raise ValueError(f"NativeIK: effectors must be integer bone indices, got {chosen.tolist()[:6]}")
    if chosen.min() < 0 or chosen.max() >= m:
        raise ValueError(f"NativeIK: effectors must be bone indices in 0..{m - 1}, got {chosen.tolist()}")
    order = topological_order(skeleton)        # RigError naming the bone: parent out of range, a cycle
    rest = np.array([np.asarray(bone.rest_T, dtype=float).reshape(4, 4) for bone in skeleton])
    length = np.array([bone.length for bone in skeleton], dtype=float)
    for name, bad in (("rest_T", ~np.isfinite(rest).all(axis=(1, 2))), ("length", ~np.isfinite(length))):
        if bad.any():
            i = int(np.argmax(bad))
            raise ValueError(f"NativeIK: skeleton[{i}].{name} is not finite: {getattr(skeleton[i], name)}")
    lower = np.concatenate([np.asarray(bone.xzx_min, dtype=float).reshape(3) for bone in skeleton])
    upper = np.concatenate([np.asarray(bone.xzx_max, dtype=float).reshape(3) for bone in skeleton])
    bad = ~(lower <= upper) | (lower == np.inf) | (upper == -np.inf)
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"NativeIK: skeleton[{i // 3}] angle {i % 3}: the limits xzx_min {lower[i]} and "
                         f"xzx_max {upper[i]} admit no angle (NaN, min > max, +inf below or -inf above; "
                         "-inf / +inf alone mean no limit)")
    return {"order": read_only(np.asarray(order, dtype=np.intc)),
            "parent": read_only(np.array([bone.parent_index for bone in skeleton], dtype=np.intc)),
            "effectors": read_only(chosen.astype(np.intc)),
            "rest": read_only(rest), "length": read_only(length),
            "lower": read_only(lower), "upper": read_only(upper)}


def check_workspace(doubles: int, m: int, k: int):
    """ValueError when ik_solve.c would refuse the workspace of m bones and k effectors."""
    if not 0 < doubles <= MAX_WORKSPACE_DOUBLES:
        raise ValueError(f"NativeIK: {m} bones and {k} effectors need {8 * doubles / 2 ** 20:.0f} MiB of "
                         f"workspace; the compiled solve takes at most {8 * MAX_WORKSPACE_DOUBLES // 2 ** 20} MiB")


def _count(value, name: str, low: int, high: int) -> int:
    try:
        count = operator.index(value)
    except TypeError:
        raise ValueError(f"NativeIK.solve: {name} must be an integer, got {value!r}") from None
    if not low <= count <= high:
        raise ValueError(f"NativeIK.solve: {name} must be in {low}..{high}, got {count}")
    return count


def _level(value, name: str):
    try:
        fine = 0 <= value < math.inf
    except TypeError:
        fine = False
    if not fine:
        raise ValueError(f"NativeIK.solve: {name} must be a finite number >= 0, got {value!r}")


def check_options(method, iterations, starts, seed, tolerance, converged, enough, stall_window,
                  stall_ratio, record_iterates, time_limit, methods, angles: int) -> tuple[int, int, int, int]:
    """``(iterations, starts, seed, stall_window)`` as ints, or ValueError naming the first of
    NativeIK.solve's options that is wrong (see its docstring).

    ``methods`` are the method names, ``angles`` is 3m (for the cap on record_iterates).
    """
    # The usual call (plain ints and floats, no recorded iterates) in one expression, a third of
    # the cost of the checks one by one below (0.9 us, 5 % of a solve of the robot arm).
    try:
        if (type(iterations) is int and type(starts) is int and type(seed) is int and type(stall_window) is int
                and 0 < iterations <= MAX_ITERATIONS and 0 < starts <= MAX_STARTS and seed >= 0
                and 0 <= stall_window <= STALL_WINDOW_MAX and starts * (iterations + 1) <= MAX_RECORDED
                and 0 <= tolerance < math.inf and 0 <= converged < math.inf and 0 <= enough < math.inf
                and 0 <= stall_ratio < math.inf and record_iterates is False
                and (time_limit is None or 0 < time_limit < math.inf) and method in methods):
            return iterations, starts, seed, stall_window
    except TypeError:           # a comparison with something that is not a number
        pass
    if method not in methods:
        raise ValueError(f"NativeIK.solve: method must be one of {tuple(methods)}, got {method!r}")
    iterations = _count(iterations, "iterations", 1, MAX_ITERATIONS)
    starts = _count(starts, "starts", 1, MAX_STARTS)
    seed = _count(seed, "seed", 0, math.inf)
    stall_window = _count(stall_window, "stall_window", 0, STALL_WINDOW_MAX)
    for value, name in ((tolerance, "tolerance"), (converged, "converged"), (enough, "enough"),
                        (stall_ratio, "stall_ratio")):
        _level(value, name)
    if not isinstance(record_iterates, (bool, np.bool_)):
        raise ValueError(f"NativeIK.solve: record_iterates must be True or False, got {record_iterates!r}")
    if time_limit is not None:
        _level(time_limit, "time_limit")
        if time_limit == 0:
            raise ValueError("NativeIK.solve: time_limit must be > 0 seconds (None: no limit), got 0")
    recorded = starts * (iterations + 1)
    if recorded > MAX_RECORDED:
        raise ValueError(f"NativeIK.solve: starts * (iterations + 1) = {recorded} energies to record; "
                         f"at most {MAX_RECORDED}")
    if record_iterates and recorded * angles > MAX_RECORDED_ANGLES:
        raise ValueError(f"NativeIK.solve: record_iterates would keep {recorded * angles} angles "
                         f"(starts * (iterations + 1) * 3m); at most {MAX_RECORDED_ANGLES}")
    return iterations, starts, seed, stall_window


def numbers(value, name: str, size: int, what: str) -> np.ndarray:
    """``value`` as a float array of ``size`` numbers (any shape), or ValueError naming ``name``.

    Finite values are checked by ik_solve.c (its status names the index).
    """
    array = value if isinstance(value, np.ndarray) else np.asarray(value)
    if array.dtype.kind not in "fiu":
        raise ValueError(f"NativeIK.solve: {name} must be {size} real numbers ({what}), got "
                         f"{type(value).__name__} of dtype {array.dtype}")
    if array.size != size:
        raise ValueError(f"NativeIK.solve: {name} must be {size} numbers ({what}), got shape {array.shape}")
    return array


def status_error(status: int, fault: int) -> Exception:
    """The exception for a negative status of ik_solve (``fault``: its info[INFO_FAULT])."""
    if status == -1:
        return MemoryError("NativeIK.solve: ik_solve could not allocate its workspace")
    if status == -4 and fault == 0:
        return ValueError("NativeIK.solve: z0 must be finite angles")
    template = _STATUS_MESSAGES.get(status, f"ik_solve failed (status {status})")
    return ValueError("NativeIK.solve: " + template.format(fault=fault, bone=fault // 3, angle=fault % 3))
