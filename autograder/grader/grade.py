"""Grade one submission: every function in isolation, every case in the sandbox.

``grade_submission(path)`` returns a Report; ``Report.gradescope()`` is the
``results.json`` Gradescope reads. The CLI (``python -m autograder``) and
the Gradescope runner call this; nbgrader's test cells use the same cases
through ``autograder.grader.nbgrader_checks``.

The bonus functions (notebook 08) are scored apart: ``score`` and
``max_score`` are the assignment's 100 points, ``bonus_score`` and
``bonus_max_score`` the bonus. The score is the automatic part of the grade;
the written questions are graded by hand in nbgrader (``autograder.grader.written``).

Design notes: docs/internals.md, section autograder/grader/grade.py.
"""
from __future__ import annotations

import dataclasses
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from kinlib.assignment import ALL_FUNCTION_NAMES, BONUS_FUNCTION_NAMES, FUNCTION_NAMES

from .. import reference
from .cases import DEFAULT_SEED, Case
from .budgets import FACTOR, FLOOR, Budget, budgets_for, provenance
from .gradescope_tests import gradescope_rows
from .judging import cases_of, judge
from .runner import (BUSY, LIMITS_ONLY_NOTICE, FunctionRun, Limits, run_function, sandbox_description,
                     sandbox_mode)
from .assignment_names import BONUS_ASSIGNMENT
from .sandbox import forks
from .submission import Source, Statement, SubmissionError, read_submission
from .written import scale_text, written_json, written_max_score, written_text

MAX_UNFINISHED_STATEMENTS = 3   # statements left out for not finishing loading; at one more, loading stops


@dataclass
class CaseResult:
    """The graded outcome of one case: what a TA and results.json see of it.

    Attributes
    ----------
    id : str
        The case's id, ``"<function>/<name>"`` (``Case.id``).
    function : str
        The assignment (or bonus) function the case calls.
    points : float
        Points earned: ``max_points`` if it passed, else 0.
    max_points : float
        What the case is worth (``Case.points``).
    passed : bool
        The case's check accepted the answer, in time.
    feedback : str
        What the student is told: the check's message, the error, or why
        the case did not run.
    visible : bool
        Shown to students before the deadline (``Case.visible``); in
        results.json hidden cases are ``"after_published"``.
    note : str
        What the case is about (``Case.note``), put above the feedback.
    output : str
        What the submission printed during the case (cut to
        ``runner.OUTPUT_CHARACTERS``).
    seconds : float
        Wall time of the case.
    cpu_seconds : float
        CPU time of the case: what the budget counts.
    budget : float
        The case's CPU budget in seconds (``autograder.grader.budgets``).
    reference_seconds : float
        The reference's CPU time for this case, measured on this machine
        (in this run, or earlier and cached: ``Report.budgets``).
    graded : bool
        False when the case was stopped by the wall guard with budget left,
        twice (``runner.BUSY``): the machine was too busy; not a score.
    """
    id: str
    function: str
    points: float
    max_points: float
    passed: bool
    feedback: str
    visible: bool
    note: str = ""
    output: str = ""
    seconds: float = 0.0
    cpu_seconds: float = 0.0
    budget: float = 0.0
    reference_seconds: float = 0.0
    graded: bool = True


@dataclass
class Part:
    """One separately scored part of a Report: the assignment's functions, or the bonus.

    Attributes
    ----------
    names : tuple of str
        Functions ``by_function`` lists first, in this order, with 0 of 0
        when none of their cases ran (the assignment's part lists every function;
        the bonus part lists only those graded).
    cases : list of CaseResult
        The part's case results, in grading order.
    problems : dict of str to str
        ``{function: why none of its cases ran}`` (load error, not defined,
        the released stub untouched, ...).
    not_written : list of str
        The functions among ``problems`` whose answer is still the released
        stub (not a wrong answer: nothing was written).
    """
    names: tuple[str, ...] = ()
    cases: list[CaseResult] = field(default_factory=list)
    problems: dict[str, str] = field(default_factory=dict)
    not_written: list[str] = field(default_factory=list)

    @property
    def score(self) -> float:
        """Points earned over the part's cases."""
        return round(sum(c.points for c in self.cases), 6)

    @property
    def max_score(self) -> float:
        """Points the part's cases are worth."""
        return round(sum(c.max_points for c in self.cases), 6)

    def by_function(self) -> dict[str, tuple[float, float]]:
        """``{function: (score, max_score)}``: ``names`` first, then any other graded."""
        return _totals(self.cases, self.names)


def _of_part(part: str, attribute: str, doc: str) -> property:
    """A read-only property of Report: ``report.<part>.<attribute>``."""
    return property(lambda report: getattr(getattr(report, part), attribute), doc=doc)


@dataclass
class Report:
    """Everything grading one submission found; ``gradescope()`` is its results.json.

    The assignment's functions and the bonus are two ``Part``s scored apart;
    ``cases``, ``problems``, ``score``, ``max_score``, ``by_function()`` and
    their ``bonus_`` twins are the parts' own, named as front ends use them.

    Attributes
    ----------
    submission : str
        The path that was graded.
    seed : int
        The seed the cases were drawn with (``cases.DEFAULT_SEED``).
    assignment : Part
        The assignment's functions (``FUNCTION_NAMES``): ``score`` and ``max_score`` (out of 100).
    bonus : Part
        The bonus functions (notebook 08): ``bonus_score``, not part of the 100.
    warnings : list of str
        What the TA and student should know that is no case's: statements
        ignored while loading, an unreadable notebook, ...
    sandbox : str
        How submissions were confined (``runner.sandbox_description()``).
    limits_only : bool
        Graded without the sandbox, with resource limits only, as the TA
        asked (``--unsandboxed``, KIN_SANDBOX=limits-only): the output's first
        line says so, and results.json's ``extra_data["limits_only"]``.
    seconds : float
        Wall time of the whole grading.
    budgets : dict
        Which CPU budgets were used (``budgets.provenance``): measured now or
        cached, and when; results.json's ``extra_data["budgets"]``.
    """
    submission: str
    seed: int
    assignment: Part = field(default_factory=lambda: Part(FUNCTION_NAMES))
    bonus: Part = field(default_factory=Part)
    warnings: list[str] = field(default_factory=list)
    sandbox: str = ""
    limits_only: bool = False
    seconds: float = 0.0
    budgets: dict = field(default_factory=dict)

    def part_of(self, function: str) -> Part:
        """The part whose score ``function``'s cases count towards."""
        return self.bonus if function in BONUS_FUNCTION_NAMES else self.assignment

    # The names front ends and tests use, each read from its part:
    cases = _of_part("assignment", "cases",
                     "list of CaseResult: the assignment functions' case results.")
    problems = _of_part("assignment", "problems",
                        "dict: ``{assignment function: why none of its cases ran}``.")
    score = _of_part("assignment", "score", "float: points earned on the assignment functions.")
    max_score = _of_part("assignment", "max_score",
                         "float: points the assignment functions' graded cases "
                         "are worth (100 when all are graded).")
    bonus_cases = _of_part("bonus", "cases", "list of CaseResult: the bonus functions' case results.")
    bonus_problems = _of_part("bonus", "problems",
                              "dict: ``{bonus function: why none of its cases ran}``.")
    bonus_score = _of_part("bonus", "score", "float: bonus points earned.")
    bonus_max_score = _of_part("bonus", "max_score",
                               "float: bonus points the graded bonus cases are worth.")

    @property
    def not_graded(self) -> list[str]:
        """Ids of the cases the machine was too busy to grade: regrade the submission."""
        return [c.id for c in (*self.cases, *self.bonus_cases) if not c.graded]

    def bonus_by_function(self) -> dict[str, tuple[float, float]]:
        """``{bonus function: (score, max_score)}`` for the bonus functions graded."""
        return self.bonus.by_function()

    def by_function(self) -> dict[str, tuple[float, float]]:
        """``{function: (score, max_score)}`` in the workbook's order."""
        return self.assignment.by_function()

    def gradescope(self) -> dict:
        """Gradescope's results.json: the assignment functions' cases as its tests (the
        automatic score, out of 100); the written questions named apart (graded by
        hand in nbgrader, never here); the bonus in ``extra_data["bonus"]`` and the
        summary output, so Gradescope's total stays the 100-point score."""
        tests = gradescope_rows(self.cases, self.assignment.not_written, self.problems)
        width = max(len(name) for name in FUNCTION_NAMES)
        summary = [scale_text(self.score, self.max_score, written_max_score())] + [
            f"  {name:{width}s} {score:g} / {most:g}" for name, (score, most) in self.by_function().items()
        ] + [f"seed {self.seed}; {self.sandbox}"] + self.warnings + [
            f"{name}: {why}" for name, why in self.problems.items()]
        extra = {"seed": self.seed,
                 "by_function": _scores_json(self.by_function()),
                 "seconds": round(self.seconds, 3),
                 "sandbox": self.sandbox, "limits_only": self.limits_only,
                 "written_questions": written_json(), "not_written": list(self.assignment.not_written),
                 "budgets": self.budgets}
        if self.not_graded:
            summary.insert(0, f"{BUSY}: {len(self.not_graded)} case(s) could not be graded "
                              f"({', '.join(self.not_graded)}); this is not a score")
            extra["not_graded"] = self.not_graded
        if self.limits_only:   # first, for the student and the TA alike
            summary.insert(0, f"{LIMITS_ONLY_NOTICE}: this submission ran with resource limits "
                              "only, not in the grader's sandbox")
        if self.bonus_cases:
            summary += self._bonus_summary()
            extra["bonus"] = {"score": self.bonus_score, "max_score": self.bonus_max_score,
                              "by_function": _scores_json(self.bonus_by_function()),
                              "tests": gradescope_rows(self.bonus_cases, self.bonus.not_written,
                                                 self.bonus_problems),
                              "not_written": list(self.bonus.not_written)}
            if written_max_score(BONUS_ASSIGNMENT):   # notebook 08's own questions, if it has any
                extra["bonus"]["written_questions"] = written_json(BONUS_ASSIGNMENT)
        return {"score": self.score, "max_score": self.max_score, "tests": tests,
                "output": "\n".join(summary), "visibility": "visible", "extra_data": extra}

    def _bonus_summary(self) -> list[str]:
        """The bonus's lines of the summary: one when it was not attempted (and one
        for its written questions, when notebook 08 has any)."""
        written = written_max_score(BONUS_ASSIGNMENT)
        written_line = [f"  {written_text(written, prefix='bonus ')}"] if written else []
        if all(name in self.bonus_problems for name in self.bonus_by_function()):
            return ["BONUS (not part of the 100): not attempted"] + written_line
        lines = [f"BONUS (not part of the 100): {self.bonus_score:g} of {self.bonus_max_score:g} points"]
        lines += written_line
        for name, (score, most) in self.bonus_by_function().items():
            why = self.bonus_problems.get(name)
            lines.append(f"  {name}: {score:g} of {most:g}" + (f" ({why.splitlines()[0]})" if why else ""))
        for case in self.bonus_cases:
            if case.visible:
                lines.append(f"  {'passed' if case.passed else 'FAILED'} {case.id}: "
                             f"{case.feedback.splitlines()[0] if case.feedback else ''}")
        return lines


@dataclass
class Program:
    """The statements file the grading children load, less the statements that did not finish.

    ``run`` is ``run_function`` on the file. When a child's loading runs out
    of its CPU budget (or hangs) in a statement (``FunctionRun.unfinished``),
    that statement is left out of the file, ``warnings`` says so once
    ("ignored while loading: <where>, line N: did not finish in 20 s of CPU"),
    and the function is run again without it. The functions the statement
    defines did not finish loading (``unfinished``: 0 on them). Every later
    child loads the file without it, so a hanging statement costs one load
    budget, not one per function: loading comes before the grader's proxies
    are installed (sandbox/child.py) and is the same whichever function a
    child grades, so what does not finish in one child would not in any.
    After MAX_UNFINISHED_STATEMENTS statements were left out, one more that
    does not finish stops loading for the rest (``gave_up``).

    Attributes
    ----------
    path : Path
        The statements file (``Source.to_json``), rewritten when one is left out.
    statements : list of Statement
        The statements in it, in order (the child's ``loading`` messages count them).
    warnings : list of str
        Where "ignored while loading: ..." goes (the Report's warnings).
    unfinished : dict of str to str
        ``{function: why it did not load}`` for the functions of left-out statements.
    gave_up : str or None
        Why no child is started any more, once loading stopped.
    """
    path: Path
    statements: list[Statement]
    warnings: list[str]
    unfinished: dict[str, str] = field(default_factory=dict)
    gave_up: str | None = None
    left_out: int = 0

    def write(self):
        self.path.write_text(Source(statements=self.statements).to_json(), encoding="utf-8")

    def problem_of(self, function: str) -> str | None:
        """Why ``function`` cannot be loaded any more, or None."""
        return self.unfinished.get(function) or self.gave_up

    def run(self, function: str, *args, **kwargs) -> FunctionRun:
        """``run_function(self.path, function, ...)``, leaving out statements that do not finish."""
        while (problem := self.problem_of(function)) is None:
            run = run_function(self.path, function, *args, **kwargs)
            if run.unfinished is None or not 0 <= run.unfinished[0] < len(self.statements):
                return run
            index, reason = run.unfinished
            if self.left_out == MAX_UNFINISHED_STATEMENTS:
                self.gave_up = (f"loading stopped: {self.left_out + 1} statements of the submission "
                                "did not finish loading (see the warnings)")
                self._say(self.statements[index], reason)
                return dataclasses.replace(run, problem=self.gave_up)
            self._leave_out(index, reason)
        return FunctionRun(function, problem=problem)

    def _say(self, statement: Statement, reason: str) -> str:
        where = f"{statement.where}, line {statement.line}"
        self.warnings.append(f"ignored while loading: {where}: {reason}")
        return where

    def _leave_out(self, index: int, reason: str):
        statement = self.statements.pop(index)
        self.left_out += 1
        self.write()
        where = self._say(statement, reason)
        for name in statement.defines:
            if name in ALL_FUNCTION_NAMES:
                self.unfinished.setdefault(name, f"did not finish loading ({where}: {reason})")


def _totals(cases, names=()) -> dict[str, tuple[float, float]]:
    """``{function: (score, max_score)}`` over ``cases``: ``names`` first (0 of 0 when
    none of their cases ran), then any other function in the order met."""
    totals = {name: [0.0, 0.0] for name in names}
    for case in cases:
        total = totals.setdefault(case.function, [0.0, 0.0])
        total[0] += case.points
        total[1] += case.max_points
    return {name: (round(score, 6), round(most, 6)) for name, (score, most) in totals.items()}


def _scores_json(totals: dict[str, tuple[float, float]]) -> dict[str, dict[str, float]]:
    """``by_function()`` as results.json spells it: ``{function: {"score", "max_score"}}``."""
    return {name: {"score": score, "max_score": most} for name, (score, most) in totals.items()}


def time_feedback(case_run, budget: Budget | None) -> str:
    """What a case that ran out of CPU budget is told: the budget and the reference's time."""
    text = (f"used up its CPU budget: stopped at {case_run.cpu_seconds:.3g} s of CPU time, "
            f"the budget is {case_run.budget:.3g} s")
    if budget is not None:
        when = f"measured at {budget.measured_at}" if budget.measured_at else "measured"
        text += (f" ({FLOOR:g} s + {FACTOR:g} x the reference's {budget.reference_seconds:.3g} s "
                 f"on this machine, {when})")
    return text


def case_result(case: Case, run: FunctionRun, budget: Budget | None) -> CaseResult:
    """The graded result of ``case`` from its function's ``run``, judged against its budget."""
    case_run = run.runs.get(case.id)
    timing = {}
    if case_run is None:   # the reason is the function's problem, said once in Report.problems
        passed, output, seconds = False, "", 0.0
        feedback = f"not run: {(run.problem or 'not run').splitlines()[0]}"
        timing["graded"] = not run.busy
    else:
        if case_run.out_of_budget:
            passed, feedback = False, time_feedback(case_run, budget)
        elif case_run.busy:
            passed, feedback = False, case_run.error
        else:
            passed, feedback = judge(case, case_run.message, case_run.error)
        output, seconds = case_run.output, case_run.seconds
        timing.update(cpu_seconds=case_run.cpu_seconds, budget=case_run.budget,
                      graded=not case_run.busy)
    if budget is not None:
        timing["reference_seconds"] = budget.reference_seconds
    return CaseResult(id=case.id, function=run.function, points=case.points if passed else 0.0,
                      max_points=case.points, passed=passed, feedback=feedback,
                      visible=case.visible, note=case.note, output=output, seconds=seconds,
                      **timing)


def grade_submission(path, seed: int = DEFAULT_SEED, limits: Limits = Limits(),
                     functions=FUNCTION_NAMES, bonus=None, budgets: dict | None = None) -> Report:
    """Grade the submission at ``path`` (.py, .ipynb or a folder of them).

    ``functions`` (of ``FUNCTION_NAMES``) count towards ``score``; ``bonus`` (bonus
    function names) towards ``bonus_score``. ``bonus=None`` means every
    bonus function when all of ``FUNCTION_NAMES`` are graded, and none when ``functions`` is
    a selection (grading one function grades just that one).

    ``budgets`` (``{case id: Budget}``) are the cases' CPU budgets; by default
    ``budgets_for`` measures the reference on this machine, once per process.
    """
    if bonus is None:
        bonus = BONUS_FUNCTION_NAMES if tuple(functions) == FUNCTION_NAMES else ()
    start = time.monotonic()
    mode = sandbox_mode()   # raises SandboxUnavailable: no sandbox and no opt-in, no grade
    report = Report(submission=str(path), seed=seed, sandbox=sandbox_description(),
                    limits_only=mode == "limits-only")
    all_cases = {name: cases_of(name, seed) for name in (*functions, *bonus)}
    if budgets is None:
        budgets = budgets_for((*functions, *bonus), seed)
    report.budgets = provenance({case.id: budgets[case.id] for cases in all_cases.values()
                                 for case in cases if case.id in budgets})
    try:
        source = read_submission(path)
    except SubmissionError as error:
        source = Source()
        report.warnings.append(str(error))
    report.warnings += source.warnings
    with tempfile.TemporaryDirectory(prefix="kin-submission-") as folder, \
            forks.submission_sandbox(Path(folder) / "submission.json", limits) as sandbox:
        program = Program(Path(folder) / "submission.json", list(source.statements), report.warnings)
        program.write()
        for name in (*functions, *bonus):
            part = report.part_of(name)
            cases = all_cases[name]
            if name in source.not_written:   # the released stub, untouched: nothing to run
                run = FunctionRun(name, problem=f"{name} is not written yet: its answer cell "
                                                f"({source.not_written[name]}) still raises "
                                                "NotImplementedError")
                part.not_written.append(name)
            else:
                payloads = [case.payload() for case in cases]
                by_id = {case.id: case for case in cases}
                references = reference.served_while_grading(name)   # never an oracle for name
                run = program.run(name, payloads, references,
                                  lambda payload: by_id[payload["id"]].callbacks, limits,
                                  budgets={case_id: budget.seconds
                                           for case_id, budget in budgets.items()},
                                  sandbox=sandbox)
            for failure in run.load_failures:   # the same in every child: said once
                warning = f"ignored while loading: {failure}"
                if warning not in report.warnings:
                    report.warnings.append(warning)
            if run.problem:
                part.problems[name] = run.problem
            part.cases += [case_result(case, run, budgets.get(case.id)) for case in cases]
    report.seconds = time.monotonic() - start
    return report
