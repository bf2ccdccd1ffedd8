"""Check the submissions corpus against the reference solution.

Run from the repository root, either way::

    .venv/bin/python -m tests.submissions.check_corpus
    .venv/bin/python tests/submissions/check_corpus.py [--scale N] [-v] [NAME ...]

Every file of the corpus (``mutants/*.py``, ``alternatives/*.py``; see build.py)
becomes a full submission (``build.submission_text``), its target's
dependencies swapped for the reference's (``autograder.reference.BUILDS_ON``),
and its target is compared with the reference on a fixed battery of inputs:
return values, exceptions, side effects and time. The base solution is
checked too, isolated and "chained". Tolerances: 1e-10, except 1e-6 for the
kinematic Jacobian (1e-5 for the chained IK gradient); line-search steps
exactly (the inputs: ``batteries.py``; the comparison: ``comparing.py``).
Prints one line per snippet, "agrees (max diff ...)" or "differs (how)";
exits 1 if a mutant agrees or an alternative (or the base) differs.
Design notes (why these tolerances): docs/internals.md, section tests/submissions/check_corpus.py.
"""
from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))
if str(HERE) not in sys.path:   # comparing.py and batteries.py, also under python -m
    sys.path.insert(0, str(HERE))

from autograder import reference  # noqa: E402
from batteries import BATTERIES  # noqa: E402
from comparing import (CASE_SECONDS, CASE_SECONDS_BY_TARGET, KEY_TOLERANCES, TOL,  # noqa: E402
                       TOLERANCES, compare, run_case)


def _load_build():
    spec = importlib.util.spec_from_file_location("_submissions_build", HERE / "build.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


build = _load_build()
NAMES = build.FUNCTION_NAMES


# ---------------------------------------------------------------------------
# Submissions
# ---------------------------------------------------------------------------

def load_submission(text, filename="<submission>"):
    namespace = {"__name__": "submission"}
    exec(compile(text, filename, "exec"), namespace)  # noqa: S102 - our own corpus
    missing = [name for name in NAMES if not callable(namespace.get(name))]
    if missing:
        raise ValueError(f"{filename}: does not define {missing}")
    return namespace


def isolate(namespace, name):
    """The submission's ``name`` with the names it builds on the reference's (as the grader)."""
    for other in reference.BUILDS_ON[name]:
        namespace[other] = getattr(reference, other)
    return namespace[name]


class Checker:
    def __init__(self, scale=1):
        self.scale = scale
        self._batteries, self._reference = {}, {}

    def battery(self, name):
        if name not in self._batteries:
            self._batteries[name] = BATTERIES[name](self.scale)
        return self._batteries[name]

    def reference(self, name):
        if name not in self._reference:
            self._reference[name] = {label: run_case(case, getattr(reference, name))
                                     for label, case in self.battery(name).items()}
        return self._reference[name]

    def check(self, fn, name, mode="isolated"):
        """(all agree?, [(label, problem or None, max diff)]) of ``fn`` against the reference."""
        tol = TOLERANCES.get(name, TOL)
        key_tol = KEY_TOLERANCES.get(mode, {})
        rows = []
        seconds = CASE_SECONDS_BY_TARGET.get(name, CASE_SECONDS)
        for label, case in self.battery(name).items():
            got = run_case(case, fn, seconds)
            problem, diff = compare(self.reference(name)[label], got, tol, key_tol)
            rows.append((label, problem, diff))
        return all(p is None for _, p, _ in rows), rows


def summary(rows, agree):
    if agree:
        worst = max((d for _, _, d in rows), default=0.0)
        return f"agrees (max diff {worst:.2g})"
    bad = [(label, problem) for label, problem, _ in rows if problem]
    label, problem = bad[0]
    more = f"; +{len(bad) - 1} more case(s)" if len(bad) > 1 else ""
    return f"differs ({problem}; on: {label}{more})"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("names", nargs="*", help="only snippets whose file stem contains one of these")
    parser.add_argument("--scale", type=int, default=1, help="multiply the random cases")
    parser.add_argument("-v", "--verbose", action="store_true", help="print every case")
    args = parser.parse_args(argv)
    checker = Checker(args.scale)
    started = time.perf_counter()
    failures = []

    def wanted(stem):
        return not args.names or any(n in stem for n in args.names)

    if wanted("base_solution"):
        print("base_solution.py")
        for mode in ("isolated", "chained"):
            for name in NAMES:
                namespace = load_submission(build.submission_text(), str(build.BASE))
                fn = isolate(namespace, name) if mode == "isolated" else namespace[name]
                agree, rows = checker.check(fn, name, mode)
                print(f"  {mode:8s} {name:38s} {summary(rows, agree)}")
                if not agree:
                    failures.append(f"base_solution {mode} {name}")
                if args.verbose:
                    for row in rows:
                        print(f"      {row[0]}: {row[1] or f'ok ({row[2]:.2g})'}")

    for kind in build.KINDS:
        print(kind)
        for path in build.snippets(kind):
            if not wanted(path.stem):
                continue
            name = build.validate(path)
            t0 = time.perf_counter()
            namespace = load_submission(build.submission_text(path), str(path))
            agree, rows = checker.check(isolate(namespace, name), name)
            ok = agree if kind == "alternatives" else not agree
            mark = "ok " if ok else "BAD"
            print(f"  {mark} {path.stem:44s} [{name}] {summary(rows, agree)}"
                  f" ({time.perf_counter() - t0:.1f} s)")
            if args.verbose:
                for row in rows:
                    print(f"      {row[0]}: {row[1] or f'ok ({row[2]:.2g})'}")
            if not ok:
                failures.append(f"{kind}/{path.name}")
    print(f"{time.perf_counter() - started:.1f} s;",
          "all as expected" if not failures else f"NOT as expected: {', '.join(failures)}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
