"""The visible checks students run: the grader's visible cases, answers included.

``python -m autograder.distribute.visible write`` evaluates the reference on every
case marked visible whose arguments are plain data (or toy energies that
describe themselves) and writes ``kinlib/visible_cases.json`` (the assignment's
functions) and ``kinlib/visible_bonus_cases.json`` (the bonus functions of
notebook 08); ``check`` compares the committed files with a fresh
computation (so does a test): the same cases, numbers equal up to the last
bits a machine's BLAS may change (``differences``).
The file holds inputs and expected outputs only, never code, so it can go
to students; ``kinlib.checks.check(name)`` runs it. Each case also carries
the grader's CPU budget rule (``autograder.grader.budgets``: floor + factor x the
reference's CPU time on the grading machine), so the check can say how close
a function is to its budget.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from kinlib.assignment import BONUS_FUNCTION_NAMES, FUNCTION_NAMES
from kinlib.serialize import encode

from .. import reference
from ..grader.budgets import FACTOR, FLOOR
from ..grader.cases import MODULES, cases_for

VISIBLE_FILE = Path(__file__).resolve().parents[2] / "kinlib" / "visible_cases.json"
BONUS_FILE = VISIBLE_FILE.with_name("visible_bonus_cases.json")
MAX_CASE_BYTES = 150_000   # keep the file small: big meshes stay in the hidden cases


def relative_tolerance(name: str) -> float:
    """The case module's ``RELATIVE_TOLERANCE`` of function ``name`` (the rule:
    autograder/grader/cases/common.py, "tolerances"); a case's tolerance here is it
    times max(1, the largest |expected|).

    A visible case carries one tolerance: the largest of the module's, one per
    output (end_effectors_objective_and_gradient has three: grad_f's 1e-6 is
    taken; the check compares proj_z exactly all the same).
    """
    return max(MODULES[name].RELATIVE_TOLERANCE.values())


class NotDescribable(Exception):
    pass


def _describe(function):
    owner = getattr(function, "__self__", None)
    if owner is not None and hasattr(owner, "describe") and function.__name__ == "gradient":
        return {"gradient": owner.describe()}
    if hasattr(function, "describe"):
        return function.describe()
    raise NotDescribable(function)


def _expected(case):
    function = getattr(reference, case.function)
    if case.probe is not None:
        f, grad_f, proj_z = function(*case.args)
        points = case.probe["points"]
        return {"f": [f(p) for p in points], "grad_f": [grad_f(p) for p in points],
                "proj_z": [proj_z(p) for p in points]}
    try:
        return function(*case.args)
    except ValueError:
        return {"raises": "ValueError"}


def _scale(value) -> float:
    arrays = []

    def collect(v):
        if isinstance(v, dict):
            for item in v.values():
                collect(item)
        elif isinstance(v, (list, tuple)):
            for item in v:
                collect(item)
        elif isinstance(v, (np.ndarray, float, int)) and not isinstance(v, bool):
            arrays.append(np.max(np.abs(np.asarray(v, dtype=float)), initial=0.0))
    collect(value)
    return max([1.0] + [float(a) for a in arrays if np.isfinite(a)])


def visible_cases(names=FUNCTION_NAMES) -> dict:
    out = {}
    for name in names:
        out[name] = []
        for case in cases_for(name):
            if not case.visible:
                continue
            try:
                args = encode(list(case.args), _describe)
            except NotDescribable:
                continue
            expected = _expected(case)
            entry = {"id": case.id.split("/", 1)[1], "note": case.note, "args": args,
                     "expected": encode(expected),
                     "tolerance": relative_tolerance(name) * (
                         0 if isinstance(expected, dict) and "raises" in expected else _scale(expected))}
            if case.probe is not None:
                entry["probe_points"] = encode(list(case.probe["points"]))
            # the grader's CPU budget rule (budgets.py): the check warns against its floor
            entry["budget"] = {"floor_seconds": FLOOR, "factor": FACTOR}
            if len(json.dumps(entry)) <= MAX_CASE_BYTES:
                out[name].append(entry)
    return out


def _text(cases) -> str:
    return json.dumps(cases, indent=None, separators=(",", ":"), allow_nan=True) + "\n"


def main(argv=None) -> int:
    import argparse
    parser = argparse.ArgumentParser(prog="python -m autograder.distribute.visible",
                                     description="Recompute the visible cases students check "
                                                 "themselves with (write), or compare them with "
                                                 "the committed files (check, the default).")
    parser.add_argument("action", nargs="?", choices=["check", "write"], default="check")
    action = parser.parse_args(argv).action
    files = {VISIBLE_FILE: _text(visible_cases()), BONUS_FILE: _text(visible_cases(BONUS_FUNCTION_NAMES))}
    if action == "write":
        for path, text in files.items():
            path.write_text(text)
            print(f"wrote {path} ({len(text) // 1024} KB)")
        return 0
    problems = [f"{path.name}: {problem}" for path, text in files.items()
                for problem in differences(json.loads(path.read_text()) if path.is_file() else None,
                                           json.loads(text))]
    print("visible cases are up to date" if not problems else
          "visible cases differ: run python -m autograder.distribute.visible write\n" + "\n".join(problems[:20]))
    return 0 if not problems else 1


# Recomputed numbers may differ from the committed ones in the last bits only
# (BLAS and libm differ between machines; a forward difference divides that by
# h = 1e-7): allowed is 1e-12 relative, or 1 % of the case's own tolerance.
SAME_RELATIVE, SAME_FRACTION_OF_TOLERANCE = 1e-12, 0.01


def differences(committed, fresh) -> list[str]:
    """What differs between the committed visible cases and a fresh computation."""
    if not isinstance(committed, dict) or committed.keys() != fresh.keys():
        return ["not the same functions"]
    found = []
    for name, cases in fresh.items():
        if [c["id"] for c in committed[name]] != [c["id"] for c in cases]:
            found.append(f"{name}: not the same cases")
            continue
        for old, new in zip(committed[name], cases):
            allowed = SAME_FRACTION_OF_TOLERANCE * new["tolerance"]
            if not _close(old, new, allowed):
                found.append(f"{name}/{new['id']}: differs beyond {max(allowed, SAME_RELATIVE):.3g}")
    return found


def _close(a, b, allowed: float) -> bool:
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_close(a[k], b[k], allowed) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_close(x, y, allowed) for x, y in zip(a, b))
    numbers = (int, float)
    if isinstance(a, numbers) and isinstance(b, numbers) and not isinstance(a, bool) \
            and not isinstance(b, bool):
        if a == b or (a != a and b != b):   # equal, or both NaN
            return True
        return abs(a - b) <= max(allowed, SAME_RELATIVE * max(1.0, abs(a)))
    return a == b


if __name__ == "__main__":
    sys.exit(main())
