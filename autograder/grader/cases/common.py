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
from autograder.course_data import course_data_path
from autograder.grader.sandbox.protocol import Unencodable, decode, encode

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

def as_array(value, shape, what="the result"):
    """``value`` as a float array of ``shape``, or a message why not."""
    if isinstance(value, Unencodable):
        return None, f"{what} is {value!r}; expected an array of shape {shape}"
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None, f"{what} is not numeric ({type(value).__name__}); expected shape {shape}"
    if array.shape != tuple(shape):
        return None, f"{what} has shape {array.shape}; expected {tuple(shape)}"
    if not np.all(np.isfinite(array)):
        return None, f"{what} contains NaN or infinity"
    return array, ""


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
        got, problem = as_array(reply.value, expected.shape, what)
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


def scale_of(*arrays) -> float:
    """1 or the largest magnitude in ``arrays``: tolerances are relative to it."""
    return max([1.0] + [float(np.max(np.abs(a), initial=0)) for a in arrays])


def bone_label(index) -> str:
    """Label for an entry of an (m, 4, 4) stack."""
    return f"bone {index[0]}, row {index[1]}, column {index[2]}"


def first_wrong_bone(skeleton):
    """``where`` for an (m, 4, 4) pose stack: the first wrong bone in tree order (a
    root, or a bone whose parent is right), named by its place in the tree, and
    how many are wrong in all (errors flow down to the children)."""
    from kinlib.bone import topological_order

    def where(expected, got, tolerance) -> str:
        wrong = {int(i) for i in np.flatnonzero(np.max(np.abs(expected - got), axis=(1, 2)) > tolerance)}
        first = next(i for i in topological_order(skeleton) if i in wrong
                     and skeleton[i].parent_index not in wrong)
        parent = skeleton[first].parent_index
        place = "a root" if parent == -1 else f"child of bone {parent}, whose pose is right"
        error = np.abs(expected[first] - got[first])
        row, column = (int(k) for k in np.unravel_index(np.argmax(error), error.shape))
        return (f"bone {first} ({place}), row {row}, column {column}: expected "
                f"{expected[first, row, column]:.12g}, got {got[first, row, column]:.12g} "
                f"(|difference| {error[row, column]:.3g} > tolerance {tolerance:.3g}); "
                f"{len(wrong)} of {len(skeleton)} bones are wrong")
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
