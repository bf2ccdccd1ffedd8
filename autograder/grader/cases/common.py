"""What a grading case is, and the checks the cases share.

A case is one call of one student function: its arguments, how many points
it is worth, and a ``check`` that turns what came back into
``(passed, feedback)``. Expected values come from ``autograder.reference``
at grading time; they are never typed in.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

import kinlib
from kinlib.checked_array import checked_array
from autograder.course_rigs import course_data_path
from autograder.grader.sandbox.protocol import decode, encode

COURSE_DATA = course_data_path()   # read once, on import (tests set it to another folder)


@dataclass
class Reply:
    """What the sandboxed child sent back for one case, decoded (``decode_reply``).

    A case's ``check`` reads it.

    Attributes
    ----------
    value : object
        The function's return value, decoded (None when the case has a probe,
        or when there is an ``error``).
    error : str or None
        What went wrong instead of an answer: the exception raised, a time-out
        or a crash. None if the function returned.
    inputs_changed : bool
        The arguments differ after the call from before it.
    shares_input : bool
        Writing into the result changed the arguments: the result shares
        memory with them (asked only when ``Case.ask_shares_input``).
    probe : dict
        For a case whose function returns callables (``Case.probe``):
        ``{callable name: [its value at each probe point]}``, and
        ``"mutated"``: the names of those that changed a point given to them.
    inputs_changed_by_callables : bool
        The arguments differ after the returned callables were evaluated.
    """
    value: object = None
    error: str | None = None
    inputs_changed: bool = False
    shares_input: bool = False
    probe: dict[str, list] = field(default_factory=dict)
    inputs_changed_by_callables: bool = False


Check = Callable[[Reply, "Case"], tuple[bool, str]]
"""A case's check: ``check(reply, case) -> (passed, feedback)``."""


@dataclass
class Case:
    """One call of a student function, worth ``points``.

    Attributes
    ----------
    id : str
        ``"<function>/<name>"``, unique among all cases; shown in feedback.
    function : str
        The assignment (or bonus) function called.
    args : tuple
        The arguments. Callables among them stay on the grader's side: the
        child gets ids (``payload``) and calls back (``callbacks``).
    check : Check
        ``check(reply, case) -> (passed, feedback)``, judging the ``Reply``
        against the reference's expected value (computed when the case is built).
    weight : float
        The case's share of the function's points, relative to its other cases.
    visible : bool
        Students see the case (``kinlib/visible_cases.json``) before the
        deadline; course-rig cases never are.
    probe : dict or None
        For a function that returns callables: ``{"names": [name of each
        returned callable], "points": [arrays to evaluate them at]}``; the
        child evaluates them and sends their values (``Reply.probe``).
        None: the return value itself is sent.
    ask_shares_input : bool
        Ask the child whether the result shares memory with the arguments
        (``Reply.shares_input``): for functions that must return a new object.
    note : str
        What the case is about, shown above its feedback.
    callbacks : dict of str to callable
        The grader-side callables among ``args``, by the id ``payload`` gave
        them (filled in by ``payload``).
    points : float
        What the case is worth; filled in by ``cases.cases_for`` from the
        function's points and the weights.
    """
    id: str
    function: str
    args: tuple
    check: Check
    weight: float = 1.0
    visible: bool = True
    probe: dict | None = None
    ask_shares_input: bool = False
    note: str = ""
    callbacks: dict[str, Callable[..., object]] = field(default_factory=dict)
    points: float = 0.0

    def payload(self) -> dict:
        """The JSON the child receives: arguments with callables as ids."""
        def register(function):
            key = f"case:{len(self.callbacks)}"
            for existing, known in self.callbacks.items():
                if known is function:
                    return existing
            self.callbacks[key] = function
            return key

        message = {"id": self.id, "args": encode(list(self.args), register),
                   "ask_shares_input": self.ask_shares_input}
        if self.probe is not None:
            message["probe"] = {"names": self.probe["names"],
                                "points": encode(list(self.probe["points"]))}
        return message


def decode_reply(message: dict | None, error: str | None) -> Reply:
    """The child's result ``message`` (``CaseRun.message``) as a Reply; ``error`` when there is none."""
    if message is None:
        return Reply(error=error or "no answer")
    reply = Reply(inputs_changed=bool(message.get("inputs_changed")),
                  shares_input=bool(message.get("shares_input")),
                  inputs_changed_by_callables=bool(message.get("inputs_changed_by_callables")))
    try:
        if "probe" in message:
            probe = message["probe"]
            reply.probe = {name: [decode(v) for v in probe.get(name, [])]
                           for name in probe if name != "mutated"}
            reply.probe["mutated"] = list(probe.get("mutated", []))
        else:
            reply.value = decode(message.get("result"))
    except Exception as problem:  # noqa: BLE001 - a malformed answer is a failed case
        reply.error = f"returned something the grader cannot read ({problem})"
    return reply


# ---- checks ------------------------------------------------------------------

def first_difference(expected, got, tolerance, label) -> str:
    """Feedback naming the worst entry, e.g. 'bone 3, row 0, col 3'."""
    error = np.abs(expected - got)
    index = np.unravel_index(np.argmax(error), error.shape)
    where = label(index) if label else str(tuple(int(i) for i in index))
    return (f"{where}: expected {expected[index]:.12g}, got {got[index]:.12g} "
            f"(|difference| {error[index]:.3g} > tolerance {tolerance:.3g})")


def close_to(expected, tolerance, label=None, what="the result", mistakes=None, where=None):
    """A check: the return value equals ``expected`` within ``tolerance`` (absolute).

    ``mistakes(case)``, if given, lists ``(description, what that mistake
    returns)`` (autograder/grader/cases/mistakes.py): a wrong answer equal to one of
    them is told which mistake it looks like. ``where(expected, got,
    tolerance)``, if given, writes the first line of the feedback instead of
    ``first_difference`` (forward kinematics names the first wrong bone).
    """
    expected = np.asarray(expected, dtype=float)

    def check(reply: Reply, case: Case):
        if reply.error:
            return False, reply.error
        got, problem = checked_array(reply.value, expected.shape, what)
        if got is None:
            return False, problem
        if np.max(np.abs(expected - got), initial=0.0) > tolerance:
            said = (where or (lambda e, g, t: first_difference(e, g, t, label)))(expected, got, tolerance)
            return False, said + _looks_like(got, tolerance, mistakes, case)
        if reply.inputs_changed:
            return False, "the values are right, but the function changed its arguments"
        return True, f"matches the reference within {tolerance:.3g}"
    return check


def _looks_like(got, tolerance, mistakes, case) -> str:
    """'\nThis matches a known mistake: ...' when ``got`` equals one, else ''."""
    if mistakes is None:
        return ""
    try:
        known = mistakes(case)
    except Exception:  # noqa: BLE001 - a hint must never cost the grading
        return ""
    for description, wrong in known:
        wrong = np.asarray(wrong, dtype=float)
        if wrong.shape == got.shape and np.max(np.abs(wrong - got), initial=0.0) <= tolerance:
            return f"\nThis matches a known mistake: {description}."
    return ""


def raises(exception_name: str):
    """A check: the call raised ``exception_name`` (or a subclass named the same)."""
    def check(reply: Reply, case: Case):
        if reply.error and reply.error.startswith("raised ") and exception_name in reply.error.split("\n")[0]:
            return True, f"raised {exception_name} as specified"
        if reply.error:
            return False, f"expected {exception_name}; {reply.error.splitlines()[0]}"
        return False, f"expected {exception_name}, but the call returned {reply.value!r:.200}"
    return check


# ---- tolerances ----------------------------------------------------------------
# The rule, stated once for every case module (and the visible checks,
# autograder/distribute/visible.py, which read the same values), is the
# docstring of scale_of.

def scale_of(*arrays) -> float:
    """1 or the largest magnitude in ``arrays``: tolerances are relative to it.

    The rule: each case module defines ``RELATIVE_TOLERANCE``, one shape everywhere:
    a dict {output: relative tolerance}, one entry per output the cases compare,
    named as the function's docstring names it ("T", "tips", "sigma"; f, grad_f and
    proj_z for end_effectors_objective_and_gradient), each argued in the comment
    above it, where it is set. A case's tolerance is absolute:
    ``RELATIVE_TOLERANCE[output] * scale``, where the scale is ``scale_of(what the
    module names)``, i.e. max(1, its largest magnitude): the result itself, or its
    translations, or the tips. A module whose entries cannot exceed 1 (rotations)
    uses the scale 1. 0.0 means exact (a copy's fields, a step size that must be
    one of the candidates).
    """
    return max([1.0] + [float(np.max(np.abs(a), initial=0)) for a in arrays])


def bone_label(index) -> str:
    """Label for an entry of an (m, 4, 4) stack."""
    return f"bone {index[0]}, row {index[1]}, column {index[2]}"


_COUNTS = ("no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten")


def bone_place(skeleton, i) -> str:
    """Where bone ``i`` is in the tree, for feedback: 'a root', or 'child of bone 3,
    two levels below root 0'."""
    parent = skeleton[i].parent_index
    if parent == -1:
        return "a root"
    depth, root = 0, i
    while skeleton[root].parent_index != -1 and depth <= len(skeleton):
        root, depth = skeleton[root].parent_index, depth + 1
    levels = _COUNTS[depth] if depth < len(_COUNTS) else str(depth)
    return f"child of bone {parent}, {levels} level{'s' if depth > 1 else ''} below root {root}"


def _first_in_tree(skeleton, wrong: set[int]) -> int:
    """The first bone of ``wrong`` in tree order whose parent is not wrong (a root if it is wrong)."""
    from kinlib.bone import topological_order
    order = list(topological_order(skeleton))
    return next((i for i in order if i in wrong and skeleton[i].parent_index not in wrong),
                next(i for i in order if i in wrong))


def _entry(expected, got, tolerance, index) -> str:
    error = abs(float(expected[index]) - float(got[index]))
    return (f"expected {expected[index]:.12g}, got {got[index]:.12g} "
            f"(|difference| {error:.3g} > tolerance {tolerance:.3g})")


def first_wrong_bone(skeleton):
    """``where`` for an (m, 4, 4) pose stack: the first wrong bone in tree order (a
    root, or a bone whose parent is right), named by its place in the tree, and
    how many are wrong in all (errors flow down to the children)."""
    def where(expected, got, tolerance) -> str:
        wrong = {int(i) for i in np.flatnonzero(np.max(np.abs(expected - got), axis=(1, 2)) > tolerance)}
        first = _first_in_tree(skeleton, wrong)
        place = bone_place(skeleton, first)
        if skeleton[first].parent_index != -1:
            place = place.replace(",", ", whose pose is right;", 1)
        error = np.abs(expected[first] - got[first])
        row, column = (int(k) for k in np.unravel_index(np.argmax(error), error.shape))
        return (f"bone {first} ({place}), row {row}, column {column}: "
                f"{_entry(expected, got, tolerance, (first, row, column))}; "
                f"{len(wrong)} of {len(skeleton)} bones are wrong")
    return where


def first_wrong_tip(skeleton, bones):
    """``where`` for stacked tips (3k,) of ``bones``: the wrong tip highest in the tree
    (of the bones asked for), named by its place, and how many tips are wrong."""
    bones = [int(j) for j in np.asarray(bones).reshape(-1)]

    def where(expected, got, tolerance) -> str:
        error = np.abs(expected - got).reshape(-1, 3)
        wrong_entries = [k for k in range(len(bones)) if np.max(error[k]) > tolerance]
        first_bone = _first_in_tree(skeleton, {bones[k] for k in wrong_entries})
        k = next(k for k in wrong_entries if bones[k] == first_bone)
        axis = int(np.argmax(error[k]))
        return (f"tip of bone {first_bone} ({bone_place(skeleton, first_bone)}; entry {3 * k + axis}, "
                f"{'xyz'[axis]}): {_entry(expected, got, tolerance, 3 * k + axis)}; "
                f"{len(wrong_entries)} of {len(bones)} tips are wrong")
    return where


def first_wrong_vertex(skeleton, W):
    """``where`` for skinned vertices (n, 3): the first wrong vertex, the bone that
    weighs most on it (of the columns of W some bone's ``weight_index`` names) and
    its place, and how many are wrong."""
    W = np.asarray(W, dtype=float)
    by_column = {bone.weight_index: i for i, bone in enumerate(skeleton) if bone.weight_index >= 0}

    def where(expected, got, tolerance) -> str:
        error = np.abs(expected - got)
        wrong = np.flatnonzero(np.max(error, axis=1) > tolerance)
        vertex = int(wrong[0])
        axis = int(np.argmax(error[vertex]))
        used = sorted(c for c in by_column if c < W.shape[1])
        column = max(used, key=lambda c: W[vertex, c], default=None)   # the first on a tie
        if column is None or W[vertex, column] == 0:
            heaviest = "no bone weighs on it"
        else:
            bone = by_column[column]
            heaviest = f"weighted most ({W[vertex, column]:.3g}) to bone {bone}, {bone_place(skeleton, bone)}"
        return (f"vertex {vertex} ({heaviest}), {'xyz'[axis]}: "
                f"{_entry(expected, got, tolerance, (vertex, axis))}; "
                f"{len(wrong)} of {len(expected)} vertices are wrong")
    return where


def first_wrong_column(skeleton, bones):
    """``where`` for a Jacobian (3k, 3m): the first wrong column block in tree order,
    named by its bone (and the bone's place) and angle, and how many columns are wrong."""
    bones = [int(j) for j in np.asarray(bones).reshape(-1)]

    def where(expected, got, tolerance) -> str:
        error = np.abs(expected - got)
        wrong_columns = np.flatnonzero(np.max(error, axis=0, initial=0.0) > tolerance)
        bone = _first_in_tree(skeleton, {int(c) // 3 for c in wrong_columns})
        column = int(next(c for c in wrong_columns if c // 3 == bone))
        row = int(np.argmax(error[:, column]))
        return (f"column {column}, bone {bone}'s θ{column % 3 + 1} (bone {bone}: {bone_place(skeleton, bone)}), "
                f"row {row} (tip of bone {bones[row // 3]}, {'xyz'[row % 3]}): "
                f"{_entry(expected, got, tolerance, (row, column))}; "
                f"{len(wrong_columns)} of {expected.shape[1]} columns are wrong")
    return where


def tip_label(bones):
    def label(index):
        k = int(index[0])
        return f"tip of bone {int(bones[k // 3])} (entry {k}, {'xyz'[k % 3]})"
    return label


def angle_label(index) -> str:
    k = int(index[-1])
    return f"bone {k // 3}, angle θ{k % 3 + 1} (entry {k})"


# ---- rigs the cases use --------------------------------------------------------

def bundled(name):
    return kinlib.bundled_rig(name)


def course_rng(rng):
    """A generator for the course-rig cases that leaves ``rng``'s own draws
    alone, so the other cases are the same whether or not the course rigs
    are on this machine."""
    return np.random.default_rng(rng.bit_generator.seed_seq.spawn(1)[0])


def course(name):
    """A course rig, or None when ../shared/course-data is not there.

    Course cases are never visible: the visible cases go to students, and the
    course's data may not be copied into what we hand out."""
    path = COURSE_DATA / f"{name}.json"
    return kinlib.read_rig(path, weights="optional") if path.is_file() else None


def keyframe_pose(rig, t):
    from autograder.reference import catmull_rom_interpolation
    return np.concatenate([catmull_rom_interpolation(keys, t) if keys else bone.xzx
                           for bone, keys in zip(rig.skeleton, rig.fk_anim)])


def posed(skeleton, A):
    from autograder.reference import copy_skeleton_at
    return copy_skeleton_at(skeleton, A)


def random_pose(rng, skeleton):
    from kinlib.random_skeleton import random_pose as pose
    return pose(rng, skeleton)


def shuffled(rng, skeleton):
    """The same skeleton with its bones listed in a random order."""
    from kinlib.random_skeleton import permute_bones
    return permute_bones(skeleton, rng.permutation(len(skeleton)))
