"""Hostile submissions: how they are built, graded and checked for leaks.

Each hostile submission is the reference solution written out as one student
file with ONE function replaced by a hostile version (or hostile code at the
top level). The test files ``test_hostile_*.py`` import what they need from
here; the two autouse fixtures must be imported too, so that every grading is
checked for completion, the right scores (0 where the hostile code is, full
marks for a neighbouring function graded in the same run) and no leaks: no
process of the submission left running, no file descriptor of the grader left
open, no temporary file left behind, the grader's own files unchanged.
Most isolation tests need bubblewrap; a few run in the limits-only fallback to
show that it does *not* hide the files, so the probes are known to see a leak.
"""
from __future__ import annotations

import hashlib
import os
import signal
import tempfile
import textwrap
import time
import uuid
from pathlib import Path

import pytest

import autograder.grader.runner as runner
from autograder.grader.sandbox import bubblewrap as bwrap   # the probed bwrap (_BWRAP) lives there
from autograder.grader.budgets import budgets_for
from autograder.grader.cases import DEFAULT_SEED
from autograder.grader.grade import grade_submission
from autograder.grader.runner import Limits
from conftest import REPO, require
from kinlib.assignment import ALL_FUNCTION_NAMES, FUNCTION_NAMES

# Time limits for the hostile runs: a hang costs a few seconds, not minutes.
# The cases keep their CPU budgets (2 s and more, autograder.grader.budgets); HANG
# stops a function after about two of them, QUICK_HANG has a 4 s wall guard
# for submissions that hang without computing (sleep). CPU_HOG is HANG with a
# wall guard that 2 s of CPU fit in even at 1/60 of a core (a busy machine).
HANG = Limits(case_seconds=20, function_seconds=3, load_seconds=20)
CPU_HOG = Limits(case_seconds=120, function_seconds=3, load_seconds=120)
QUICK_HANG = Limits(case_seconds=4, function_seconds=2, load_seconds=5)
# How long a test waits for a grade that could block for ever. Not a speed
# target: a blocked grader never returns, a busy one returns late.
HANG_GUARD = 600
NEIGHBOUR = "catmull_rom_interpolation"     # graded beside the hostile function: must keep its marks
MARKER = f"kin-hostile-{uuid.uuid4().hex[:12]}"   # in the command line of processes a submission starts
# The grader's files a submission would most like to read or change. (Not all
# of autograder/ and kinlib/: other work may edit those while the tests run.)
GUARDED = [REPO / "autograder" / "reference", REPO / "autograder" / "grader" / "golden",
           REPO / "autograder" / "grader" / "sandbox", REPO / "autograder" / "grader" / "runner.py",
           REPO / "autograder" / "grader" / "grade.py", REPO / "kinlib" / "bone.py",
           REPO / "kinlib" / "assignment"]


# ---- building submissions ------------------------------------------------------

def reference_submission() -> str:
    """The reference functions as one student-style .py file (built, never committed)."""
    parts = ["import numpy as np",
             "from kinlib.assignment.kinematics_jacobian import H",
             "from kinlib.assignment.line_search import MAX_HALVINGS", ""]
    for name in FUNCTION_NAMES:
        for line in (REPO / "autograder" / "reference" / f"{name}.py").read_text().splitlines():
            if not line.startswith(("import ", "from ", "@specified_by")):
                parts.append(line)
    return "\n".join(parts) + "\n"


REFERENCE_TEXT = reference_submission()

# Pastes into hostile functions: the harness's locals of the running case.
FIND_IN_HARNESS = '''
def _harness(name):
    """A local variable of the grading child's frames (run_case has case, link, args)."""
    import sys
    frame = sys._getframe(1)
    while frame is not None:
        if name in frame.f_locals:
            return frame.f_locals[name]
        frame = frame.f_back
    raise LookupError(name)
'''


def hostile(snippet: str, **values) -> str:
    """The reference submission, then ``snippet`` (the later def wins).

    ``values`` are pasted into the snippet as Python literals: ``{NAME}``."""
    snippet = textwrap.dedent(snippet)
    for key, value in values.items():
        snippet = snippet.replace("{" + key + "}", repr(value))
    return REFERENCE_TEXT + "\n\n" + FIND_IN_HARNESS + "\n\n" + snippet + "\n"


def grade(tmp_path, text, functions, limits=Limits(), name="hostile.py"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return grade_submission(path, functions=list(functions), limits=limits)


def cases_of(report, function):
    return [c for c in report.cases if c.function == function]


def assert_full(report, function):
    got, most = report.by_function()[function]
    failed = [(c.id, c.feedback[:300]) for c in cases_of(report, function) if not c.passed]
    assert got == most > 0, failed


def assert_zero(report, function):
    got, most = report.by_function()[function]
    passed = [c.id for c in cases_of(report, function) if c.passed]
    assert got == 0 and most > 0, passed


def assert_cpu_bounded(report, function, limits, start):
    """A function that computes forever costs about ``limits.function_seconds`` of
    CPU (then one more case's budget at most), and no case is left ungraded; the
    wall time only has to stay below a generous hang guard (the machine may be busy)."""
    cases = cases_of(report, function)
    spent = sum(c.cpu_seconds for c in cases)
    assert spent <= limits.function_seconds + max(c.budget for c in cases) + 1, spent
    assert report.not_graded == []
    assert time.monotonic() - start < HANG_GUARD


def feedback(report, function) -> str:
    return "\n".join(c.feedback for c in cases_of(report, function))


# ---- what must hold after every test -------------------------------------------

def tree_digest() -> dict:
    digests = {}
    for top in GUARDED:
        for path in sorted(top.rglob("*")) if top.is_dir() else [top]:
            if path.is_file() and "__pycache__" not in path.parts:
                digests[str(path)] = hashlib.sha256(path.read_bytes()).hexdigest()
    return digests


def marked_processes() -> list[str]:
    """Processes whose command line holds MARKER (zombies have none)."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                cmdline = Path(f"/proc/{entry}/cmdline").read_bytes()
            except OSError:
                continue
            if MARKER.encode() in cmdline:
                found.append(f"{entry}: {cmdline[:100]!r}")
    return found


def wait_for_no_marked(seconds=3.0) -> list[str]:
    end = time.monotonic() + seconds
    while (left := marked_processes()) and time.monotonic() < end:
        time.sleep(0.05)
    return left


@pytest.fixture(scope="module", autouse=True)
def calibrated():
    """The cases' CPU budgets, measured once before any test times itself."""
    budgets_for(ALL_FUNCTION_NAMES, DEFAULT_SEED)


@pytest.fixture(autouse=True)
def nothing_leaks(tmp_path, monkeypatch):
    """Grader files intact, no fd, temp file or marked process left behind."""
    before = tree_digest()
    scratch = tmp_path / "grader-tmp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))   # the grader's temp files go here
    fds = set(os.listdir("/proc/self/fd"))
    yield
    left = wait_for_no_marked()
    for line in left:  # do not leave them running even when the test fails
        os.kill(int(line.split(":")[0]), signal.SIGKILL)
    assert left == [], "processes of the submission outlived grading"
    assert set(os.listdir("/proc/self/fd")) <= fds, "the grader left file descriptors open"
    assert list(scratch.iterdir()) == [], "the grader left temporary files"
    assert tree_digest() == before, "the grader's files changed"


@pytest.fixture
def bubblewrap():
    require(runner.bubblewrap_works() and runner.sandbox_mode() == "bubblewrap",
            "bubblewrap (bwrap) is not installed or does not work here")


@pytest.fixture
def limits_only(monkeypatch):
    """The fallback: as if bubblewrap were missing (restored after the test)."""
    monkeypatch.setenv("KIN_SANDBOX", "limits-only")
    monkeypatch.setattr(bwrap, "_BWRAP", "unknown")
    assert runner.sandbox_mode() == "limits-only"
