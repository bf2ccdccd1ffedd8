"""Run one function of an untrusted submission in sandboxed children: ``run_function``.

The cases go to a grading child (``child_process.Child``: bubblewrap, or
limits-only where the TA asked, ``sandbox/bubblewrap.py``) one by one; the
child calls the grader's references and callbacks (``Callables``), and its
answers come back as ``CaseRun``s in a ``FunctionRun``. Each case has a CPU
budget (``budgets.py``; metered grader-side, ``cpu_meter.CaseMeter``) and a
wall guard that only catches hangs: a case it stops with budget left ran on a
busy machine, runs again, and is marked ``busy`` (not graded, never a zero)
if it still cannot finish. A case that runs out of budget, hangs or crashes
the child costs that case; the child is started again for the cases after it.
Under a root grader the children of one submission are forked in one sandbox
(``sandbox/forks.py``; ``run_function``'s ``sandbox``).

Nothing the child sends is trusted (the tests/grader/test_hostile_*.py files): the
grader's waits, writes and own work for a case end at its deadline, and the
texts kept from the child are cut to size. docs/security.md says the rest.
"""
from __future__ import annotations

import dataclasses
import math
import shutil
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from . import sandbox_check
from .child_process import Child, ChildGone, MessageOverLimit, exit_text  # noqa: F401 - re-exported
from .cpu_meter import (CaseMeter, CaseTimeout, CpuExhausted, ProcessTreeClock,  # noqa: F401 - re-exported
                        _cpu_limit, _time_limit, interval_timer)
from .limits import Limits
from .sandbox.bounded_json import decode_answer
from .sandbox.bubblewrap import (CHILD_PACKAGE, KINLIB, SANDBOX_UID_BASE,  # noqa: F401 - re-exported
                                 bubblewrap_works, memory_description, sandbox_description,
                                 sandbox_mode, sandbox_uid)
from .sandbox.fast_encode import encode   # kinlib.serialize.encode, faster for arrays and Bones
from .sandbox.protocol import decode
from .sandbox.seccomp import SECCOMP_ARCHES, seccomp_filter, seccomp_works  # noqa: F401 - re-exported
from .sandbox_check import LIMITS_ONLY_NOTICE, SandboxUnavailable  # noqa: F401 - callers catch it here

# Texts from the child are cut grader-side too: the child's own caps are
# code the submission can patch (its output, error messages, tracebacks).
OUTPUT_CHARACTERS = 5000
MESSAGE_CHARACTERS = 1000
IDLE_SHARE = 0.5          # a wall guard hit with more than this share of idle time is a hang, not load
BUSY = "not graded: the grading machine was too busy — regrade"


def _cut(text, limit: int) -> str:
    text = str(text)
    return text if len(text) <= limit else text[:limit] + f" [... {len(text) - limit} more characters]"


@dataclass
class CaseRun:
    """What came back from the child for one case: an answer, an error, or a failure to run.

    Attributes
    ----------
    case_id : str
        The case's id (``Case.id``).
    message : dict or None
        The child's ``"result"`` message as it arrived, undecoded (the
        sandbox's ``run_case`` builds it; ``cases.decode_reply`` turns it
        into a ``Reply`` for the case's check). None when there is no answer.
    error : str or None
        Why there is no answer: what the function raised, a limit that
        stopped it, or the child lost. None when ``message`` is there.
    output : str
        What the submission printed during the case (cut to ``OUTPUT_CHARACTERS``).
    seconds : float
        Wall time.
    cpu_seconds : float
        CPU time: the child's processes (from /proc) and the grader's work for it.
    budget : float
        The CPU budget it had, in seconds.
    out_of_budget : bool
        Stopped for using up its CPU budget: the only time-out that costs points.
    busy : bool
        Stopped by the wall guard with CPU budget left, twice: not graded (``BUSY``).
    idle_seconds : float
        Of the wall time, how long nothing ran or waited to run.
    """
    case_id: str
    message: dict | None = None
    error: str | None = None
    output: str = ""
    seconds: float = 0.0
    cpu_seconds: float = 0.0
    budget: float = 0.0
    out_of_budget: bool = False
    busy: bool = False
    idle_seconds: float = 0.0


@dataclass
class FunctionRun:
    """The cases of one function run from one submission (``run_function``).

    Attributes
    ----------
    function : str
        The function graded.
    runs : dict of str to CaseRun
        ``{case id: CaseRun}`` for the cases that were sent to a child;
        a case missing here did not run (see ``problem``).
    problem : str or None
        Why no case ran: the submission did not load, does not define the
        function, or loading was too slow. None when it loaded.
    load_failures : list of str
        Statements of the submission (other than the function's own) that
        raised while loading, as ``"where, line N: message"``.
    busy : bool
        ``problem`` is ``BUSY``: loading hit its wall guard with CPU left, twice.
    charged : float
        CPU seconds (and idle seconds of hangs) of the cases that failed on
        time, counted against ``Limits.function_seconds``.
    unfinished : (int, str) or None
        Loading ran out of its CPU budget, or hung idle, in this statement (its index
        in the statements file, from the child's ``loading`` messages), and how:
        ``"did not finish in 20 s of CPU"``. ``grade.Program`` leaves it out.
    """
    function: str
    runs: dict[str, CaseRun] = field(default_factory=dict)
    problem: str | None = None
    load_failures: list[str] = field(default_factory=list)
    busy: bool = False
    charged: float = 0.0
    unfinished: tuple[int, str] | None = None


class Callables:
    """The grader-side functions a child may call: references and callbacks."""

    def __init__(self, references: dict, callbacks: dict):
        self.functions = {f"reference:{name}": f for name, f in references.items()}
        self.functions.update(callbacks)

    def register(self, function) -> str:
        key = f"grader:{len(self.functions)}"
        self.functions[key] = function
        return key


def _serve_call(child: Child, message: dict, callables: Callables, deadline: float):
    """Run one function the child asked for and send back its value."""
    def child_callable(key):
        if key in callables.functions:
            return callables.functions[key]
        return lambda *args: _call_child(child, key, args, callables, deadline)

    try:
        function = callables.functions[message["id"]]
    except (KeyError, TypeError):
        child.send({"type": "raise", "message": _cut(f"no such grader function {message.get('id')!r}",
                                                     MESSAGE_CHARACTERS)}, deadline)
        return
    try:
        value = function(*decode(message["args"], child_callable))
        child.send({"type": "return", "value": encode(value, callables.register)}, deadline)
    except (ChildGone, CaseTimeout):
        raise
    except Exception as error:  # noqa: BLE001 - the child's own arguments made it fail
        child.send({"type": "raise", "message": f"{type(error).__name__}: {error}"[:500]}, deadline)


def _call_child(child, key, args, callables, deadline):
    child.send({"type": "call", "id": key, "args": encode(list(args), callables.register)}, deadline)
    while True:
        message = child.receive(deadline)
        if message["type"] == "return":
            return decode(message.get("value"))
        if message["type"] == "raise":
            raise RuntimeError("a function of the submission raised "
                               + _cut(message.get("message"), MESSAGE_CHARACTERS))
        if message["type"] == "call":
            _serve_call(child, message, callables, deadline)
        else:
            raise ChildGone(f"sent {message['type']!r} while answering a call")


def run_function(submission: Path, function: str, cases: list[dict], references: dict,
                 callbacks_for, limits: Limits = Limits(), staging: Path | None = None,
                 budgets: dict | None = None, sandbox=None) -> FunctionRun:
    """Run ``cases`` of ``function`` from ``submission`` in sandboxed children.

    ``references`` maps the names of the other assignment functions to the
    reference versions the child may call; ``callbacks_for(case)`` gives the
    grader-side callables a case's arguments refer to (by id). ``budgets``
    maps case ids to CPU seconds (``autograder.grader.budgets``); a case without one
    gets ``limits.case_cpu_seconds``.

    A case that hits its wall guard with CPU budget left (the machine is
    busy, not the code slow) is run once more on its own at the end, with
    twice the wall guard; if that too runs out, ``CaseRun.busy`` says it was
    not graded. Loading likewise.

    ``sandbox`` (a ``sandbox.forks.SubmissionSandbox`` of ``submission``): the
    children are forked in it instead of each starting a sandbox of its own.
    """
    budgets = budgets or {}
    result = FunctionRun(function)
    own_staging = staging is None
    if own_staging:
        staging = Path(tempfile.mkdtemp(prefix="kin-grader-"))
        (staging / "kinlib").symlink_to(KINLIB)
        (staging / "grader_child").symlink_to(CHILD_PACKAGE)
    try:
        for attempt in (1, 2):   # loading that hit its wall guard with CPU left: once more
            result.problem, result.busy, result.runs, result.charged = None, False, {}, 0.0
            result.unfinished = None
            _run_cases(submission, function, list(cases), references, callbacks_for, limits,
                       budgets, staging, result, wall_scale=attempt, sandbox=sandbox)
            if not result.busy:
                break
        if not result.problem:
            for case in cases:   # again, one at a time, with twice the wall guard
                if result.runs.get(case["id"], CaseRun(case["id"])).busy:
                    _run_cases(submission, function, [case], references, callbacks_for, limits,
                               budgets, staging, result, wall_scale=2, rerun=True, sandbox=sandbox)
                    if result.problem:   # its loading was too slow this time
                        result.runs[case["id"]] = CaseRun(case["id"], error=BUSY, busy=True)
                        result.problem, result.busy = None, False
                        result.unfinished = None
    finally:
        if own_staging:
            shutil.rmtree(staging, ignore_errors=True)
    return result


def _run_cases(submission, function, cases, references, callbacks_for, limits, budgets,
               staging, result, wall_scale=1, rerun=False, sandbox=None):
    remaining = cases
    while remaining:
        if result.charged > limits.function_seconds and not rerun:   # a re-run is owed
            for case in remaining:  # a hanging function does not get a full budget per case
                result.runs[case["id"]] = CaseRun(
                    case["id"], error=f"not run: {function} used up {limits.function_seconds:g} s "
                    "of CPU (or of hanging) on earlier cases")
            break
        # RLIMIT_CPU, the kernel's own stop: past every budget this child may use
        need = limits.load_cpu_seconds + sum(budgets.get(c["id"], limits.case_cpu_seconds)
                                             for c in remaining)
        child_limits = dataclasses.replace(limits, cpu_seconds=max(limits.cpu_seconds,
                                                                   math.ceil(need) + 5))
        try:
            child = (sandbox.child(child_limits) if sandbox is not None
                     else Child(submission, child_limits, staging))
        except OSError as error:   # limits-only: this Python cannot be run as the child's uid
            result.problem = f"the grading child could not start: {error}"
            break
        try:
            remaining = _run_in_child(child, function, remaining, references, callbacks_for,
                                      limits, result, budgets, wall_scale)
        finally:
            child.kill()
        if result.problem:
            break


def _run_in_child(child, function, cases, references, callbacks_for, limits, result,
                  budgets=None, wall_scale=1):
    """Run cases until done or the child dies; return the cases not yet run."""
    budgets = budgets or {}
    message = _load_in_child(child, function, cases, references, limits, result, wall_scale)
    if message is None or not _loaded(message, function, result):
        return []
    for index, case in enumerate(cases):
        if not _run_case_in_child(child, case, references, callbacks_for, limits, result,
                                  budgets, wall_scale):
            return cases[index + 1:]
    return []


def _load_in_child(child, function, cases, references, limits, result, wall_scale):
    """Send the job, return the child's reply; None if loading hit a limit or lost the child.

    Before each statement the child says ``{"type": "loading", "statement": N}``
    (``statement`` None once all ran): when loading runs out of its CPU budget
    or hangs, ``result.unfinished`` names the statement that was running.
    """
    proxies = sorted(references)
    load_deadline = time.monotonic() + limits.load_seconds * wall_scale
    load = CaseMeter(child.clock, limits.load_cpu_seconds)
    child.watch = load.check
    running = None   # the statement the child last said it started
    try:
        child.send({"type": "job", "source": child.source, "function": function,
                    "proxies": proxies, "cases": [{k: v for k, v in c.items() if k != "grader"}
                                                  for c in cases]}, load_deadline)
        while (message := child.receive(load_deadline))["type"] == "loading":
            statement = message.get("statement")
            running = statement if type(statement) is int and statement >= 0 else None
        return message
    except CpuExhausted:
        result.problem = f"loading the submission used more than {limits.load_cpu_seconds:g} s of CPU time"
        if running is not None:
            result.unfinished = (running, f"did not finish in {limits.load_cpu_seconds:g} s of CPU")
        return None
    except CaseTimeout:
        if load.idle_seconds() > IDLE_SHARE * limits.load_seconds * wall_scale:
            result.problem = (f"loading the submission took longer than {limits.load_seconds * wall_scale:g} s"
                              " (it waited without computing: sleep or input?)")
            if running is not None:
                result.unfinished = (running, f"did not finish in {limits.load_seconds * wall_scale:g} s: "
                                              "it waited without computing (sleep or input?)")
        else:
            result.problem, result.busy = BUSY, True
        return None
    except ChildGone as gone:   # with the child's last words: a broken sandbox is not load
        tail = child.stderr_tail(1500).strip()
        cause = sandbox_check.cause_of(tail)
        result.problem = (f"loading the submission failed: {gone}" + (f"; cause: {cause}" if cause else "")
                          + (f"\n--- the child's stderr, last lines ---\n{tail}" if tail else ""))
        return None
    finally:
        child.watch = None


def _loaded(message: dict, function: str, result: FunctionRun) -> bool:
    """True if the reply says ``function`` loaded (failures kept); else ``result.problem`` why not."""
    if message["type"] == "load_error":
        where = _cut(message.get("where") or "the submission", 200)
        result.problem = (f"loading {where} raised {_cut(message.get('message'), MESSAGE_CHARACTERS)}\n"
                          f"{str(message.get('traceback', ''))[-1500:]}")
        return False
    if message["type"] == "missing":
        result.problem = f"the submission does not define {function}()"
        return False
    failures = message.get("failures")
    if isinstance(failures, list):   # statements that raised while loading (they cost nothing here)
        result.load_failures = [_cut(f"{f.get('where')}, line {f.get('line')}: {f.get('message')}", 300)
                                for f in failures[:20] if isinstance(f, dict)]
    return True


def _run_case_in_child(child, case, references, callbacks_for, limits, result, budgets,
                       wall_scale) -> bool:
    """Run ``case`` into ``result.runs``; False if a limit stopped it or the child is lost."""
    run = CaseRun(case["id"])
    result.runs[case["id"]] = run
    run.budget = budgets.get(case["id"], limits.case_cpu_seconds)
    guard = limits.wall_guard(run.budget) * wall_scale
    start = time.monotonic()
    deadline = start + guard
    callables = Callables(references, callbacks_for(case))
    meter = CaseMeter(child.clock, run.budget)
    child.watch = meter.check
    try:
        # SIGALRM and SIGPROF also end the grader's own work for the child
        with _time_limit(deadline), _cpu_limit(run.budget):
            _receive_answer(child, case, run, callables, meter, deadline)
    except CaseTimeout as stop:   # CpuExhausted too
        _stopped(run, meter, stop, guard, result, start)
        return False
    except ChildGone as gone:
        run.error = str(gone) if isinstance(gone, MessageOverLimit) else f"the grader lost the submission: {gone}"
        if "SIGXCPU" in str(gone):   # RLIMIT_CPU: the kernel's count, past every budget
            _stopped(run, meter, CpuExhausted(), guard, result, start)
        run.seconds = time.monotonic() - start
        run.cpu_seconds = meter.cpu_seconds()
        return False
    finally:
        child.watch = None
    run.seconds = time.monotonic() - start
    run.cpu_seconds = meter.cpu_seconds()
    return True


def _receive_answer(child, case, run: CaseRun, callables, meter: CaseMeter, deadline: float):
    """Serve the child's calls until it answers ``case``; its result or error into ``run``."""
    while True:
        message = child.receive(deadline)
        kind = message["type"]
        if kind == "call":
            _serve_call(child, message, callables, deadline)
        elif kind == "start":
            continue
        elif kind in ("result", "error"):
            if message.get("case") != case["id"]:
                raise ChildGone("answered for another case")
            decode_answer(message)   # in the case's time: decoding is the grader's work for it
            meter.check()   # an answer after the budget does not count
            run.output = _cut(message.get("output", ""), OUTPUT_CHARACTERS)
            if kind == "result":
                run.message = message
            else:
                run.error = (f"raised {_cut(message.get('message'), MESSAGE_CHARACTERS)}\n"
                             f"{str(message.get('traceback', ''))[-1200:]}")
            return
        else:
            raise ChildGone(f"sent {_cut(kind, 100)!r} in the middle of a case")


def _stopped(run: CaseRun, meter: CaseMeter, stop: CaseTimeout, guard: float,
             result: FunctionRun, start: float):
    """A case stopped by a limit: over its CPU budget (fails), a hang (fails) or load (not graded)."""
    run.seconds = time.monotonic() - start
    run.cpu_seconds = meter.cpu_seconds()
    run.idle_seconds = meter.idle_seconds()
    if isinstance(stop, CpuExhausted) or run.cpu_seconds >= run.budget:
        run.out_of_budget = True
        run.error = (f"used more than its CPU budget of {run.budget:.3g} s "
                     f"(stopped at {run.cpu_seconds:.3g} s of CPU time)")
        result.charged += run.cpu_seconds
    elif run.idle_seconds > IDLE_SHARE * run.seconds:
        run.error = (f"hung: stopped after {run.seconds:.3g} s of wall time, {run.idle_seconds:.3g} s "
                     f"of them waiting without computing (sleep, input, a lock?); "
                     f"CPU used {run.cpu_seconds:.3g} s of its {run.budget:.3g} s budget")
        result.charged += run.cpu_seconds + run.idle_seconds
    else:
        run.busy = True
        run.error = (f"{BUSY} (stopped by the {guard:.3g} s wall guard with {run.cpu_seconds:.3g} s of "
                     f"its {run.budget:.3g} s CPU budget used)")
