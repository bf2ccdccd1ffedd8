"""Grade one submission: every function in isolation, every case in the sandbox.

``grade_submission(path)`` returns a Report; ``Report.gradescope()`` is the
``results.json`` Gradescope reads. The CLI (``python -m autograder``) and
the Gradescope runner call this; nbgrader's test cells use the same cases
through ``autograder.nbgrader_tests``.

The bonus functions (notebook 08) are graded the same way, but their
results go to ``Report.bonus_cases`` and are scored apart: ``score`` and
``max_score`` stay the ten functions' 100 points, ``bonus_score`` and
``bonus_max_score`` are the bonus; results.json has them under
``extra_data["bonus"]`` and in its summary output.
"""
from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from kinlib.assignment import ALL_FUNCTION_NAMES, BONUS_FUNCTION_NAMES, FUNCTION_NAMES

from . import reference
from .cases import DEFAULT_SEED, cases_for, decode_reply
from .budgets import FACTOR, FLOOR, Budget, budgets_for
from .runner import BUSY, FunctionRun, Limits, run_function, sandbox_description
from .submission import Source, SubmissionError, read_submission


@dataclass
class CaseResult:
    id: str
    function: str
    points: float
    max_points: float
    passed: bool
    feedback: str
    visible: bool
    note: str = ""
    output: str = ""
    seconds: float = 0.0            # wall time
    cpu_seconds: float = 0.0        # CPU time, what the budget counts
    budget: float = 0.0             # its CPU budget (autograder.budgets)
    reference_seconds: float = 0.0  # the reference's CPU time for this case, measured in this run
    graded: bool = True             # False: stopped by the wall guard with budget left, twice (BUSY)


@dataclass
class Report:
    submission: str
    seed: int
    cases: list[CaseResult] = field(default_factory=list)
    problems: dict = field(default_factory=dict)   # function -> why none of its cases ran
    bonus_cases: list[CaseResult] = field(default_factory=list)
    bonus_problems: dict = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    sandbox: str = ""
    seconds: float = 0.0

    @property
    def not_graded(self) -> list[str]:
        """Ids of the cases the machine was too busy to grade: regrade the submission."""
        return [c.id for c in (*self.cases, *self.bonus_cases) if not c.graded]

    @property
    def score(self) -> float:
        return round(sum(c.points for c in self.cases), 6)

    @property
    def max_score(self) -> float:
        return round(sum(c.max_points for c in self.cases), 6)

    @property
    def bonus_score(self) -> float:
        return round(sum(c.points for c in self.bonus_cases), 6)

    @property
    def bonus_max_score(self) -> float:
        return round(sum(c.max_points for c in self.bonus_cases), 6)

    def bonus_by_function(self) -> dict[str, tuple[float, float]]:
        """``{bonus function: (score, max_score)}`` for the bonus functions graded."""
        return _totals(self.bonus_cases)

    def by_function(self) -> dict[str, tuple[float, float]]:
        """``{function: (score, max_score)}`` in the workbook's order."""
        return _totals(self.cases, FUNCTION_NAMES)

    def gradescope(self) -> dict:
        """Gradescope's results.json: the ten functions' cases as its tests (score out
        of 100); the bonus in ``extra_data["bonus"]`` and the summary output, so
        Gradescope's total stays the 100-point score."""
        tests = [_gradescope_test(case) for case in self.cases]
        width = max(len(name) for name in FUNCTION_NAMES)
        summary = [f"{self.score:g} of {self.max_score:g} points"] + [
            f"  {name:{width}s} {score:g} / {most:g}" for name, (score, most) in self.by_function().items()
        ] + [f"seed {self.seed}; {self.sandbox}"] + self.warnings + [
            f"{name}: {why}" for name, why in self.problems.items()]
        extra = {"seed": self.seed,
                 "by_function": {name: {"score": score, "max_score": most}
                                 for name, (score, most) in self.by_function().items()},
                 "seconds": round(self.seconds, 3)}
        if self.not_graded:
            summary.insert(0, f"{BUSY}: {len(self.not_graded)} case(s) could not be graded "
                              f"({', '.join(self.not_graded)}); this is not a score")
            extra["not_graded"] = self.not_graded
        if self.bonus_cases:
            summary += self._bonus_summary()
            extra["bonus"] = {"score": self.bonus_score, "max_score": self.bonus_max_score,
                              "by_function": {name: {"score": score, "max_score": most}
                                              for name, (score, most)
                                              in self.bonus_by_function().items()},
                              "tests": [_gradescope_test(case) for case in self.bonus_cases]}
        return {"score": self.score, "max_score": self.max_score, "tests": tests,
                "output": "\n".join(summary), "visibility": "visible", "extra_data": extra}


    def _bonus_summary(self) -> list[str]:
        """The bonus's lines of the summary: one when it was not attempted."""
        if all(name in self.bonus_problems for name in self.bonus_by_function()):
            return ["BONUS (not part of the 100): not attempted"]
        lines = [f"BONUS (not part of the 100): {self.bonus_score:g} of {self.bonus_max_score:g} points"]
        for name, (score, most) in self.bonus_by_function().items():
            why = self.bonus_problems.get(name)
            lines.append(f"  {name}: {score:g} of {most:g}" + (f" ({why.splitlines()[0]})" if why else ""))
        for case in self.bonus_cases:
            if case.visible:
                lines.append(f"  {'passed' if case.passed else 'FAILED'} {case.id}: "
                             f"{case.feedback.splitlines()[0] if case.feedback else ''}")
        return lines


def _totals(cases, names=()) -> dict[str, tuple[float, float]]:
    """``{function: (score, max_score)}`` over ``cases``: ``names`` first (0 of 0 when
    none of their cases ran), then any other function in the order met."""
    totals = {name: [0.0, 0.0] for name in names}
    for case in cases:
        total = totals.setdefault(case.function, [0.0, 0.0])
        total[0] += case.points
        total[1] += case.max_points
    return {name: (round(score, 6), round(most, 6)) for name, (score, most) in totals.items()}


def _gradescope_test(case: CaseResult) -> dict:
    text = case.feedback
    if case.note:
        text = f"{case.note}\n{text}"
    if case.output:
        text += f"\n--- printed output ---\n{case.output}"
    return {"name": case.id, "score": round(case.points, 6),
            "max_score": round(case.max_points, 6),
            "status": "passed" if case.passed else "failed",
            "output": text,
            "visibility": "visible" if case.visible else "after_published"}


def judge(case, message: dict | None, error: str | None) -> tuple[bool, str]:
    """Run a case's check on what came back; a check that fails is a failed case."""
    try:
        passed, feedback = case.check(decode_reply(message, error), case)
    except Exception as problem:  # noqa: BLE001 - garbage answers must not crash grading
        return False, f"the answer could not be checked: {type(problem).__name__}: {problem}"
    return bool(passed), str(feedback)


_CASES = {}


def _cases_of(name: str, seed: int):
    """``cases_for(name, seed)``, built once per process (and course-data folder).

    Building the cases computes the reference's expected values (about a
    second for all twelve functions); a batch reuses them. Grading never
    changes a Case: its arguments reach the child as JSON, and ``payload``
    registers the same callables under the same ids every time.
    """
    from .cases import common

    key = (name, seed, str(common.COURSE_DATA))
    if key not in _CASES:
        _CASES[key] = cases_for(name, seed)
    return _CASES[key]


def time_feedback(case_run, budget: Budget | None) -> str:
    """What a case that ran out of CPU budget is told: the budget and the reference's time."""
    text = (f"used up its CPU budget: stopped at {case_run.cpu_seconds:.3g} s of CPU time, "
            f"the budget is {case_run.budget:.3g} s")
    if budget is not None:
        text += (f" ({FLOOR:g} s + {FACTOR:g} x the reference's {budget.reference_seconds:.3g} s "
                 "on this machine, measured in this grading run)")
    return text


def grade_submission(path, seed: int = DEFAULT_SEED, limits: Limits = Limits(),
                     functions=FUNCTION_NAMES, bonus=None, budgets: dict | None = None) -> Report:
    """Grade the submission at ``path`` (.py, .ipynb or a folder of them).

    ``functions`` (of the ten) count towards ``score``; ``bonus`` (bonus
    function names) towards ``bonus_score``. ``bonus=None`` means every
    bonus function when all ten are graded, and none when ``functions`` is
    a selection (grading one function grades just that one).

    ``budgets`` (``{case id: Budget}``) are the cases' CPU budgets; by default
    ``budgets_for`` measures the reference on this machine, once per process.
    """
    if bonus is None:
        bonus = BONUS_FUNCTION_NAMES if tuple(functions) == FUNCTION_NAMES else ()
    start = time.monotonic()
    report = Report(submission=str(path), seed=seed, sandbox=sandbox_description())
    all_cases = {name: _cases_of(name, seed) for name in (*functions, *bonus)}
    if budgets is None:
        budgets = budgets_for((*functions, *bonus), seed)
    try:
        source = read_submission(path)
    except SubmissionError as error:
        source = Source()
        report.warnings.append(str(error))
    report.warnings += source.warnings
    with tempfile.TemporaryDirectory(prefix="kin-submission-") as folder:
        program = Path(folder) / "submission.json"
        program.write_text(source.to_json(), encoding="utf-8")
        for name in (*functions, *bonus):
            is_bonus = name in BONUS_FUNCTION_NAMES
            cases = all_cases[name]
            if name in source.not_written:   # the released stub, untouched: nothing to run
                run = FunctionRun(name, problem=f"{name} is not written yet: its answer cell "
                                                f"({source.not_written[name]}) still raises "
                                                "NotImplementedError")
            else:
                payloads = [case.payload() for case in cases]
                by_id = {case.id: case for case in cases}
                references = {other: getattr(reference, other)
                              for other in ALL_FUNCTION_NAMES if other != name}
                run = run_function(program, name, payloads, references,
                                   lambda payload: by_id[payload["id"]].callbacks, limits,
                                   budgets={case_id: budget.seconds
                                            for case_id, budget in budgets.items()})
            for failure in run.load_failures:   # the same in every child: said once
                warning = f"ignored while loading: {failure}"
                if warning not in report.warnings:
                    report.warnings.append(warning)
            if run.problem:
                (report.bonus_problems if is_bonus else report.problems)[name] = run.problem
            for case in cases:
                case_run = run.runs.get(case.id)
                budget = budgets.get(case.id)
                timing = {}
                if case_run is None:   # the reason is the function's problem, said once above
                    passed, output, seconds = False, "", 0.0
                    feedback = f"not run: {(run.problem or 'not run').splitlines()[0]}"
                    timing["graded"] = not run.busy
                else:
                    if case_run.out_of_budget:
                        passed, feedback = False, time_feedback(case_run, budget)
                    elif case_run.busy:
                        passed, feedback = False, case_run.error
                    else:
                        passed, feedback = judge(case, case_run.reply, case_run.error)
                    output, seconds = case_run.output, case_run.seconds
                    timing.update(cpu_seconds=case_run.cpu_seconds, budget=case_run.budget,
                                  graded=not case_run.busy)
                if budget is not None:
                    timing["reference_seconds"] = budget.reference_seconds
                (report.bonus_cases if is_bonus else report.cases).append(CaseResult(
                    id=case.id, function=name, points=case.points if passed else 0.0,
                    max_points=case.points, passed=passed, feedback=feedback,
                    visible=case.visible, note=case.note, output=output, seconds=seconds,
                    **timing))
    report.seconds = time.monotonic() - start
    return report
