"""nbgrader's front end: the grader's cases, run in the notebook's own kernel.

At ``nbgrader autograde`` each test cell of the workbook ends with::

    importlib.import_module("autograder.grader.nbgrader_checks").points("forward_kinematics", forward_kinematics)

put there by autograde itself (``nbgrader_test_cells.GraderCases``, set up by
``course init``; the released cell only calls ``kinlib.hidden_checks``).
``points(name, function)`` returns the function's score (a float), the cell's
last expression, so the cell is worth exactly what the CLI gives: same cases
(``cases_for(name, seed)``), same reply encoding, same judge (``judging.judge``),
same rounding. It never raises for a wrong answer and keeps the student's
output out of the cell. A function not written yet (missing, or still the
stub) scores 0 at once with one line, and no case is built.
``check(name, function)`` is the all-or-nothing variant (AssertionError);
``run_cases`` returns one ``CaseResult`` per case. The kernel is the sandbox
(``autograder.grader.sandbox_kernel``); CPU budgets follow the CLI's rule
(``budgets_in_process``). The CLI is the authority where the two differ.
Design notes: docs/internals.md, section autograder/grader/nbgrader_checks.py.
"""
from __future__ import annotations

import ast
import contextlib
import inspect
import json
import signal
import sys
import textwrap
import time
import traceback

import kinlib.assignment as _stubs
# the ten and the two bonus functions (notebook 08, whose test cells are worth
# the bonus points: nbgrader grades it as its own notebook)
from kinlib.assignment import ALL_FUNCTION_NAMES

from .. import reference
from .cases import DEFAULT_SEED, cases_for, points_of
from .budgets import CALIBRATION_BUDGET, Budget
from .grade import CaseResult, time_feedback
from .judging import judge
from .runner import BUSY, Callables, CaseRun, Limits, interval_timer
from .sandbox.child import TRACEBACK_LIMIT, CappedWriter, Link, Remote, _one_line, run_case
from .sandbox.protocol import decode, encode
from .submission import is_stub

__all__ = ["check", "function_problem", "points", "run_cases", "score_of", "table"]

_MISSING = object()


# ---- running the cases in this process -----------------------------------------

def _wire(message):
    """``message`` as the other end of the sandbox's channel reads it (a JSON round trip)."""
    return json.loads(json.dumps(message, allow_nan=True))


class _CaseTimeout(BaseException):
    """Raised by the alarm when a case runs past its wall guard."""


class _OutOfBudget(BaseException):
    """Raised by the CPU timer (SIGPROF) when a case has used up its CPU budget."""


class _InProcessLink(Link):
    """The child's ``Link`` with the grader in the same process.

    The child side (``register``, ``callable_for``, ``Remote`` proxies) is the
    child's own code; the grader side repeats ``runner._serve_call`` and
    ``runner._call_child``: every argument and value crosses as the JSON the
    channel would carry, and errors come back as the same RuntimeErrors.
    """

    def __init__(self):
        self.local = {}       # child's callables handed to the grader ("child:N")
        self.grader = Callables({}, {})   # "reference:NAME", "case:N", "grader:N"

    def start_case(self, references: dict, callbacks: dict):
        """A fresh set of grader callables for one case, as the runner makes them."""
        self.grader = Callables(references, callbacks)

    def _grader_register(self, function) -> str:
        return self.grader.register(function)

    def _grader_callable(self, key):
        if key in self.grader.functions:
            return self.grader.functions[key]
        return lambda *args: self._call_child(key, args)

    def _call_child(self, key, args):
        """The grader calls a callable the submission gave it."""
        message = _wire(encode(list(args), self._grader_register))
        try:
            function = self.local[key]
            value = function(*decode(message, self.callable_for))
            answer = _wire(encode(value, self.register))
        except Exception as error:  # noqa: BLE001 - as Link.answer reports it
            raise RuntimeError(f"a function of the submission raised {_one_line(error)}") from None
        return decode(answer)

    def call(self, remote_id, args):
        """The submission calls a reference or a case's callable."""
        message = _wire(encode(list(args), self.register))
        function = self.grader.functions.get(remote_id)
        if function is None:
            raise RuntimeError(f"no such grader function {remote_id!r}")
        try:
            value = function(*decode(message, self._grader_callable))
            answer = _wire(encode(value, self._grader_register))
        except Exception as error:  # noqa: BLE001 - as runner._serve_call reports it
            raise RuntimeError(f"{type(error).__name__}: {error}"[:500]) from None
        return decode(answer, self.callable_for)


@contextlib.contextmanager
def _references_in(function, name: str, link: _InProcessLink):
    """The functions ``name`` builds on point at the reference while grading it.

    As the child's ``install_proxies``, with the CLI's rule
    (``reference.BUILDS_ON``: nothing that would answer for ``name``): in the
    function's globals and in ``kinlib.assignment``; put back afterwards.
    """
    try:
        namespace = getattr(inspect.unwrap(function), "__globals__", None)
    except ValueError:
        namespace = None
    saved_namespace, saved_stubs = {}, {}
    try:
        for other in reference.served_while_grading(name):
            proxy = Remote(link, f"reference:{other}")
            if namespace is not None:
                saved_namespace[other] = namespace.get(other, _MISSING)
                namespace[other] = proxy
            saved_stubs[other] = getattr(_stubs, other)
            setattr(_stubs, other, proxy)
        yield
    finally:
        for other, value in saved_namespace.items():
            if value is _MISSING:
                namespace.pop(other, None)
            else:
                namespace[other] = value
        for other, value in saved_stubs.items():
            setattr(_stubs, other, value)


@contextlib.contextmanager
def _captured(writer: CappedWriter):
    """What the case prints goes to ``writer`` (the child's stdout and stderr)."""
    saved = sys.stdout, sys.stderr
    sys.stdout = sys.stderr = writer
    try:
        yield
    finally:
        sys.stdout, sys.stderr = saved


@contextlib.contextmanager
def _time_limits(cpu_seconds: float, wall_seconds: float):
    """Raise _OutOfBudget after ``cpu_seconds`` of this process's CPU time
    (ITIMER_PROF) and _CaseTimeout after ``wall_seconds`` of wall time.

    With the runner's ``interval_timer``: by signals, so only in the main
    thread (where a kernel runs its cells), and each only when no one else
    uses its timer (pytest-timeout, say); elsewhere the budget is checked
    after the call (``run_cases``) and nbgrader's cell timeout is the only stop.
    """
    with interval_timer(signal.ITIMER_PROF, signal.SIGPROF, cpu_seconds, _OutOfBudget), \
            interval_timer(signal.ITIMER_REAL, signal.SIGALRM, wall_seconds, _CaseTimeout):
        yield


def _run_one(function, case, link, references, budget: float, wall_seconds: float):
    """One case: ``(message, error, cpu_seconds, stop)``; stop is None, "cpu" or "wall"."""
    payload = _wire(case.payload())
    link.start_case(references, case.callbacks)
    message, error, stop = None, None, None
    cpu_start = time.process_time()
    try:
        with _time_limits(budget, wall_seconds):
            message = _wire(run_case(function, payload, link))
    except _OutOfBudget:
        stop = "cpu"
    except _CaseTimeout:
        stop = "wall"
    except KeyboardInterrupt:
        raise   # nbgrader's own timeout interrupts the kernel: let the cell fail
    except BaseException as problem:  # noqa: BLE001 - SystemExit too, as in the child
        trace = traceback.format_exc()[-TRACEBACK_LIMIT:]
        error = f"raised {_one_line(problem)}\n{trace[-1200:]}"
    cpu = time.process_time() - cpu_start
    if stop == "wall" and cpu >= budget:
        stop = "cpu"
    if stop is None and cpu > budget:   # no SIGPROF here (a thread): the budget still holds
        stop, message, error = "cpu", None, None
    return message, error, cpu, stop


_BUDGETS = {}


def budgets_in_process(function_name: str, seed: int = DEFAULT_SEED) -> dict:
    """``{case id: Budget}``: the reference's CPU time per case, measured here
    (in this kernel, the way ``run_cases`` measures a submission), once per
    process; the budget is ``budgets.FLOOR + budgets.FACTOR x`` it, as the CLI's."""
    key = (function_name, seed)
    if key not in _BUDGETS:
        cases = cases_for(function_name, seed)
        references = reference.served_while_grading(function_name)
        function = getattr(reference, function_name)
        link = _InProcessLink()
        measured = {}
        with _references_in(function, function_name, link):
            for case in cases:
                with _captured(CappedWriter()):
                    message, error, cpu, stop = _run_one(function, case, link, references,
                                                         CALIBRATION_BUDGET, 10 * CALIBRATION_BUDGET)
                measured[case.id] = Budget.from_reference(cpu)
        _BUDGETS[key] = measured
    return _BUDGETS[key]


def _still_the_stub(function) -> bool:
    """True if ``function`` is the released answer cell, untouched (its body
    only raises NotImplementedError; ``submission.is_stub``)."""
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(function)))
    except (OSError, TypeError, SyntaxError):
        return False
    return bool(tree.body) and is_stub(tree.body[0])


def function_problem(function_name: str, function) -> str | None:
    """Why no case of ``function_name`` can run on ``function`` (it is not defined, or
    it is still the released stub), or None. Builds and runs nothing."""
    if not callable(function):
        return f"the submission does not define {function_name}()"
    if _still_the_stub(function):   # as the CLI: nothing to run, nothing to calibrate
        return (f"{function_name} is not written yet: its answer cell still raises "
                "NotImplementedError")
    return None


def _problem_line(function_name: str, problem: str) -> str:
    """The one line a function none of whose cases can run gets, instead of the table."""
    return f"{function_name}: 0 / {points_of(function_name):g} points: {problem}; none of its cases ran"


def run_cases(function_name: str, function, seed: int = DEFAULT_SEED,
              limits: Limits = Limits(), budgets: dict | None = None) -> list[CaseResult]:
    """Run and judge every case of ``function_name`` on ``function``, in this process.

    ``budgets`` (``{case id: Budget}``) default to ``budgets_in_process``: the
    reference timed in this process. A case over its CPU budget fails and is
    told the budget and the reference's time; one stopped by the wall guard
    with budget left is run again with twice the guard, and if that too runs
    out it is marked ``graded=False`` (the machine was too busy).
    """
    if function_name not in ALL_FUNCTION_NAMES:
        raise ValueError(f"run_cases: function_name must be one of {ALL_FUNCTION_NAMES}, "
                         f"got {function_name!r}")
    cases = cases_for(function_name, seed)
    problem = function_problem(function_name, function)
    if problem is not None:   # nothing to run, nothing to calibrate
        return [_case_result(function_name, case, False, problem) for case in cases]
    if budgets is None:
        budgets = budgets_in_process(function_name, seed)
    references = reference.served_while_grading(function_name)   # as the CLI: never an oracle
    link = _InProcessLink()
    results = []
    charged = 0.0   # CPU time of cases that ran out of budget (as the runner's FunctionRun.charged)
    stopped = None
    with _references_in(function, function_name, link):
        for case in cases:
            if stopped:
                results.append(_case_result(function_name, case, False, stopped))
                continue
            result, stop = _run_and_judge(function_name, function, case, link, references,
                                          budgets.get(case.id), limits)
            results.append(result)
            if stop == "cpu":
                charged += result.cpu_seconds
                if charged > limits.function_seconds:
                    stopped = (f"not run: {function_name} used up {limits.function_seconds:g} s "
                               "of CPU on earlier cases")
    return results


def _case_result(function_name: str, case, passed: bool, feedback: str, output: str = "",
                 seconds: float = 0.0, **timing) -> CaseResult:
    """The CaseResult of ``case``: its points if ``passed``, else none."""
    return CaseResult(
        id=case.id, function=function_name, points=case.points if passed else 0.0,
        max_points=case.points, passed=passed, feedback=feedback, visible=case.visible,
        note=case.note, output=output, seconds=seconds, **timing)


def _run_and_judge(function_name: str, function, case, link, references, budget,
                   limits: Limits):
    """``(CaseResult, stop)``: ``case`` run within ``budget`` (a wall stop once more) and judged."""
    seconds_allowed = budget.seconds if budget else limits.case_cpu_seconds
    writer = CappedWriter()
    case_start = time.monotonic()
    for attempt in (1, 2):   # the wall guard with CPU left: once more, twice as long
        with _captured(writer):
            message, error, cpu, stop = _run_one(
                function, case, link, references, seconds_allowed,
                limits.wall_guard(seconds_allowed) * attempt)
        if stop != "wall":
            break
    seconds = time.monotonic() - case_start
    timing = dict(cpu_seconds=cpu, budget=seconds_allowed, graded=stop != "wall",
                  reference_seconds=budget.reference_seconds if budget else 0.0)
    if stop == "cpu":
        passed = False
        feedback = time_feedback(CaseRun(case.id, cpu_seconds=cpu, budget=seconds_allowed),
                                 budget)
    elif stop == "wall":
        passed, feedback = False, BUSY
    else:
        passed, feedback = judge(case, message, error)
    return _case_result(function_name, case, passed, feedback, writer.take(), seconds,
                        **timing), stop


def score_of(results: list[CaseResult]) -> float:
    """The function's score, summed and rounded as ``Report.by_function`` does."""
    total = 0.0
    for result in results:
        total += result.points
    return round(total, 6)


def table(results: list[CaseResult], seed: int = DEFAULT_SEED) -> str:
    """A short per-case table: pass/fail, points, case, first line of feedback."""
    if not results:
        return "no cases"
    name = results[0].function
    maximum = round(sum(r.max_points for r in results), 6)
    lines = [f"{name}: {score_of(results):g} / {maximum:g} points "
             f"({sum(r.passed for r in results)} of {len(results)} cases passed; seed {seed})"]
    width = max(len(r.id.split("/", 1)[-1]) for r in results)
    for r in results:
        case = r.id.split("/", 1)[-1]
        mark = "ok  " if r.passed else "FAIL"
        hidden = " (hidden)" if not r.visible else ""
        line = f"  {mark} {r.points:5.2f}/{r.max_points:<5.2f} {case:{width}s}"
        if not r.passed:
            first = (r.feedback.splitlines() or [""])[0]
            line += f"  {first[:160]}{hidden}"
        elif hidden:
            line += hidden
        lines.append(line)
    return "\n".join(lines)


def points(function_name: str, function, seed: int = DEFAULT_SEED, show: bool = True) -> float:
    """The function's score on the grader's cases; the last expression of a test cell.

    Prints the per-case table (unless ``show`` is false) and returns the
    score, which nbgrader takes as the cell's partial credit. Never raises
    for a wrong answer. A function not defined or not written yet
    (``function_problem``) gets 0 and one line, and no case is built.
    """
    problem = function_problem(function_name, function)
    if problem is not None:
        if show:
            print(_problem_line(function_name, problem))
        return 0.0
    results = run_cases(function_name, function, seed)
    if show:
        print(table(results, seed))
    busy = [r.id for r in results if not r.graded]
    if busy:   # nbgrader has no "not graded": the cell errors, naming the cases, for the TA to regrade
        raise RuntimeError(f"{function_name}: {BUSY}: {', '.join(busy)} hit the wall-clock "
                           "guard twice with CPU budget left; run nbgrader autograde again")
    return score_of(results)


def check(function_name: str, function, seed: int = DEFAULT_SEED,
          show: bool = True) -> tuple[float, float]:
    """``(score, max_score)`` when every case passes; AssertionError otherwise (one line,
    and no case built, for a function not defined or not written yet)."""
    problem = function_problem(function_name, function)
    if problem is not None:
        if show:
            print(_problem_line(function_name, problem))
        raise AssertionError(_problem_line(function_name, problem))
    results = run_cases(function_name, function, seed)
    if show:
        print(table(results, seed))
    failed = [r for r in results if not r.passed]
    score, maximum = score_of(results), round(sum(r.max_points for r in results), 6)
    if failed:
        details = []
        for r in failed:
            feedback = "\n      ".join(r.feedback.splitlines()[:6])
            details.append(f"  {r.id}: {feedback}" + (f"\n      printed: {r.output[:300]}"
                                                       if r.output else ""))
        raise AssertionError(f"{function_name}: {len(failed)} of {len(results)} cases failed "
                             f"({score:g} / {maximum:g} points)\n" + "\n".join(details))
    return score, maximum
