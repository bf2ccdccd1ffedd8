"""CPU budgets of the grading cases, measured on this machine when grading starts.

A case's budget is ``FLOOR + FACTOR x`` the reference's CPU time for that
case, measured here, in the same sandbox and the same way as a submission
(``runner.CaseMeter``). CPU time does not grow with the machine's load, so
a correct submission gets the same marks anywhere; wall-clock limits only
guard against hangs (``Limits.wall_guard``), never a zero.
``budgets_for(functions, seed)`` measures once per machine (cached on disk by
``autograder.grader.budget_cache``) and once per process; ``calibrate`` is the
measurement; each Budget's ``provenance`` says when and whether cached.
``reference_program()`` is the reference as one student-style submission.
Design notes: docs/internals.md, section autograder/grader/budgets.py.
"""
from __future__ import annotations

import dataclasses
import tempfile
from dataclasses import dataclass
from pathlib import Path

from kinlib.assignment import ALL_FUNCTION_NAMES

from .. import reference
from . import budget_cache
from .cases import common
from .judging import cases_of, judge
from .limits import Limits
from .reference_source import solution_source
from .runner import run_function
from .sandbox import forks
from .submission import read_submission

FACTOR = 10.0      # a submission may take ten times the reference's CPU time ...
FLOOR = 2.0        # ... plus two CPU seconds (first-call imports, Python loops on small inputs:
                   # a loop over the tentacle's vertices takes 0.5 s where the reference takes 0.003 s)
CALIBRATION_BUDGET = 60.0   # CPU seconds the reference itself may take per case while measured
ATTEMPTS = 3       # a reference case the machine was too busy to time is measured again


class CalibrationError(RuntimeError):
    """The reference could not be timed: it did not load or failed a case (the grader
    is broken here), or, with ``busy`` True, the machine was too busy to time it."""

    def __init__(self, message: str, busy: bool = False):
        super().__init__(message)
        self.busy = busy


@dataclass(frozen=True)
class Budget:
    """The CPU budget of one case, and the reference's CPU time it comes from.

    ``measured_at`` is when the reference's time was measured (UTC,
    ``budget_cache.now``), ``cached`` True when it was read from the disk
    cache rather than measured by this process.
    """
    reference_seconds: float
    seconds: float
    measured_at: str = ""
    cached: bool = False

    @classmethod
    def from_reference(cls, reference_seconds: float, measured_at: str = "",
                       cached: bool = False) -> Budget:
        return cls(reference_seconds, FLOOR + FACTOR * reference_seconds, measured_at, cached)

    def describe(self) -> str:
        return (f"CPU budget {self.seconds:.3g} s = {FLOOR:g} s + {FACTOR:g} x the reference's "
                f"{self.reference_seconds:.3g} s on this machine")


def reference_program() -> str:
    """The reference of every assignment function (bonus too) as one .py submission."""
    return "\n\n".join(solution_source(name) for name in ALL_FUNCTION_NAMES)


_MEASURED = {}


def budgets_for(functions, seed: int, limits=None, recalibrate: bool = False) -> dict[str, Budget]:
    """``{case id: Budget}`` for the cases of ``functions``.

    Read from the disk cache where it holds this machine's measurement for
    this grader and these cases (``budget_cache``), else measured
    (``calibrate``) and written there; kept in memory for the rest of the
    process either way. ``recalibrate``: measure again, whatever either holds.
    """
    def memo_key(name):
        return (name, seed, str(common.COURSE_DATA))

    missing = [name for name in functions if recalibrate or memo_key(name) not in _MEASURED]
    keys = {}
    to_measure = []
    for name in missing:
        cases = cases_of(name, seed)
        keys[name] = budget_cache.fingerprint(name, [case.payload() for case in cases], seed)
        stored = None if recalibrate else budget_cache.load(keys[name], [case.id for case in cases])
        if stored is None:
            to_measure.append(name)
            continue
        seconds, measured_at = stored
        _MEASURED[memo_key(name)] = {case_id: Budget.from_reference(value, measured_at, cached=True)
                                     for case_id, value in seconds.items()}
    if to_measure:
        measured_at = budget_cache.now()
        measured = calibrate(to_measure, seed, limits)
        for name in to_measure:
            own = {case_id: dataclasses.replace(budget, measured_at=measured_at)
                   for case_id, budget in measured.items() if case_id.split("/", 1)[0] == name}
            _MEASURED[memo_key(name)] = own
            budget_cache.save(keys[name], {case_id: budget.reference_seconds
                                           for case_id, budget in own.items()}, measured_at)
    budgets = {}
    for name in functions:
        budgets.update(_MEASURED[memo_key(name)])
    return budgets


def provenance(budgets: dict[str, Budget]) -> dict:
    """Which budgets were used, as results.json says it: ``{"measured": "now" | "cached" |
    "now and cached", "measured_at": [UTC times, oldest first], "cache": folder}``."""
    sources = {budget.cached for budget in budgets.values()}
    measured = {frozenset(): "none", frozenset({False}): "now", frozenset({True}): "cached"}.get(
        frozenset(sources), "now and cached")
    return {"measured": measured,
            "measured_at": sorted({b.measured_at for b in budgets.values() if b.measured_at}),
            "cache": str(budget_cache.cache_folder())}


def calibrate(functions, seed: int, limits=None) -> dict[str, Budget]:
    """Grade the reference on the cases of ``functions`` and time each case.

    Raises CalibrationError if the reference fails a case, or if a case
    still hits its wall guard after ATTEMPTS tries (the machine is too busy
    to grade at all).
    """
    limits = limits or Limits()
    measured = {}
    with tempfile.TemporaryDirectory(prefix="kin-calibrate-") as folder:
        source = Path(folder) / "reference.py"
        source.write_text(reference_program(), encoding="utf-8")
        program = Path(folder) / "reference.json"   # the statements, as grade_submission hands them over
        program.write_text(read_submission(source).to_json(), encoding="utf-8")
        with forks.submission_sandbox(program, limits) as sandbox:   # as a submission is graded
            _time_functions(functions, seed, limits, program, sandbox, measured)
    return measured


def _time_functions(functions, seed, limits, program, sandbox, measured):
    """``calibrate``'s measurement of ``functions`` into ``measured``, in ``sandbox``."""
    for name in functions:
        cases = cases_of(name, seed)
        by_id = {case.id: case for case in cases}
        references = reference.served_while_grading(name)   # as grade_submission
        todo = list(cases)
        for _ in range(ATTEMPTS):
            run = run_function(program, name, [case.payload() for case in todo], references,
                               lambda payload: by_id[payload["id"]].callbacks, limits,
                               budgets={case.id: CALIBRATION_BUDGET for case in todo},
                               sandbox=sandbox)
            if run.problem and not run.busy:
                raise CalibrationError(f"the reference of {name} did not load: {run.problem}")
            again = []
            for case in todo:
                case_run = run.runs.get(case.id)
                if case_run is None or case_run.busy:
                    again.append(case)
                    continue
                passed, feedback = judge(case, case_run.message, case_run.error)
                if not passed:
                    raise CalibrationError(f"the reference fails {case.id}: {feedback}")
                measured[case.id] = Budget.from_reference(case_run.cpu_seconds)
            todo = again
            if not todo:
                break
        if todo:
            raise CalibrationError("the machine was too busy to time the reference on "
                                   + ", ".join(case.id for case in todo), busy=True)
