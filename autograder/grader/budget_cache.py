"""The reference's CPU times per case, kept on disk between grading runs on one machine.

``budgets.calibrate`` grades the reference on every case (several seconds);
what it measured is kept in
``$XDG_CACHE_HOME/kinematics-workbook/budgets/<function>-<key>.json``
(``~/.cache`` without XDG_CACHE_HOME), one file per function, written
atomically. The key (``fingerprint``) hashes everything the time depends on:
the grader's version, the function's cases, the CPU, the sandbox mode, Python
and numpy. Any change, an unreadable file or a missing case means measuring
again; so does ``--recalibrate``. A measurement from another CPU is never used.
Design notes: docs/internals.md, section autograder/grader/budget_cache.py.
"""
from __future__ import annotations

import hashlib
import json
import os
import platform
import sys
import time
from pathlib import Path

from .sandbox.bubblewrap import sandbox_mode
from .sandbox_check import SandboxUnavailable

FORMAT = "kinematics-workbook budgets 1"   # what the files say they are


def cache_folder() -> Path:
    """Where the budgets are kept: ``$XDG_CACHE_HOME/kinematics-workbook/budgets``."""
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "kinematics-workbook" / "budgets"


def cpu_model() -> str:
    """The CPU's model name from /proc/cpuinfo (the architecture where it has none)."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as file:
            for line in file:
                name, _, value = line.partition(":")
                if name.strip() in ("model name", "Model", "cpu model", "Hardware"):
                    return value.strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine() -> dict:
    """What the reference's CPU time depends on about this machine and this Python."""
    import numpy

    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        usable = os.cpu_count()
    try:
        sandbox = sandbox_mode()
    except SandboxUnavailable:   # nothing is graded then; the key need not be usable
        sandbox = "none"
    return {"cpu_model": cpu_model(), "cpu_count": os.cpu_count(), "usable_cpus": usable,
            "architecture": platform.machine(), "python": platform.python_version(),
            "python_executable": os.path.abspath(sys.executable),   # the children's interpreter
            "python_implementation": sys.implementation.name, "numpy": numpy.__version__,
            "sandbox": sandbox}


def cases_digest(payloads: list[dict]) -> str:
    """sha256 of a function's case payloads (``Case.payload()``) as JSON."""
    text = json.dumps(payloads, sort_keys=True, allow_nan=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def fingerprint(function: str, payloads: list[dict], seed: int) -> dict:
    """Every part of the cache key of ``function``'s budgets (see the module docstring)."""
    from .batch import grader_version
    return {"function": function, "seed": seed, "grader_version": grader_version(),
            "cases": cases_digest(payloads), "machine": machine()}


def path_of(parts: dict) -> Path:
    """The file of the budgets with key ``parts`` (``fingerprint``)."""
    key = hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()[:20]
    return cache_folder() / f"{parts['function']}-{key}.json"


def load(parts: dict, case_ids) -> tuple[dict[str, float], str] | None:
    """``({case id: reference CPU seconds}, measured at)`` from the cache, or None.

    None when there is no file for ``parts``, it cannot be read or parsed, it
    was written for another key (its ``key`` differs), or it lacks one of
    ``case_ids``, or a time is not a number >= 0.
    """
    try:
        stored = json.loads(path_of(parts).read_text(encoding="utf-8"))
        if stored.get("format") != FORMAT or stored.get("key") != parts:
            return None
        seconds = {case_id: float(stored["reference_seconds"][case_id]) for case_id in case_ids}
        measured_at = str(stored["measured_at"])
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None
    if not all(0.0 <= value < float("inf") for value in seconds.values()):
        return None
    return seconds, measured_at


def save(parts: dict, seconds: dict[str, float], measured_at: str) -> Path | None:
    """Keep ``{case id: reference CPU seconds}`` for ``parts``; the file, or None if it
    cannot be written (a read-only home: the next run measures again, nothing fails)."""
    from .batch import write_atomically
    path = path_of(parts)
    text = json.dumps({"format": FORMAT, "key": parts, "measured_at": measured_at,
                       "reference_seconds": seconds}, indent=1, sort_keys=True)
    try:
        write_atomically(path, text)
    except OSError:
        return None
    return path


def now() -> str:
    """This moment as the cache writes it (UTC, to the second)."""
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
