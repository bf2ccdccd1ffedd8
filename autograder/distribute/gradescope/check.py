"""Gradescope's autograder, run here on one submission: ``make gradescope-check SUBMISSION=PATH``.

    python -m autograder.distribute.gradescope.check PATH [--zip ZIP] [--results FILE]

does what Gradescope does with ``autograder.zip``, on this machine and with
this Python (not the image's: ``setup.sh`` is not run):

1. builds the zip as ``make gradescope`` would (or takes ``--zip``);
2. unpacks it into a fresh ``/autograder`` tree in a temporary folder (``source/``
   with the zip's modes, ``run_autograder`` at the root, ``submission/``, ``results/``);
3. copies PATH (a file, or a folder's contents) into ``submission/``;
4. runs ``run_autograder`` there (``GRADESCOPE_ROOT``; ``PYTHON`` is this
   interpreter), showing its output as the staff would see it;
5. copies ``results/results.json`` to ``--results`` (default
   ``build/gradescope-check/results.json``) and prints the score and the
   tests below full marks.

The exit status is run_autograder's (0: graded; 1: not graded, no score
recorded; 2: bad arguments). The temporary tree is removed.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

from . import build

DEFAULT_RESULTS = build.REPO / "build" / "gradescope-check" / "results.json"


def unpack(zip_path: Path, root: Path) -> Path:
    """A fresh ``/autograder`` in ``root``: the zip in source/ (with its modes),
    run_autograder at the root, empty submission/ and results/."""
    source = root / "source"
    with zipfile.ZipFile(zip_path) as archive:
        archive.extractall(source)
        for info in archive.infolist():   # extractall drops the modes
            os.chmod(source / info.filename, (info.external_attr >> 16) & 0o777)
    shutil.copy2(source / "run_autograder", root / "run_autograder")
    (root / "submission").mkdir()
    (root / "results").mkdir()
    return root


def run_autograder(root: Path, python: str = sys.executable, capture: bool = True,
                   timeout: float = 900) -> subprocess.CompletedProcess:
    """``root/run_autograder`` as Gradescope runs it: from ``root``, with the
    grader's own environment only (no PYTHONPATH or course-data override)."""
    env = dict(os.environ, GRADESCOPE_ROOT=str(root), PYTHON=python)
    env.pop("PYTHONPATH", None)
    env.pop("KINLIB_COURSE_DATA", None)
    return subprocess.run([str(root / "run_autograder")], env=env, cwd=root, text=True,
                          capture_output=capture, timeout=timeout)


def _copy_submission(path: Path, into: Path):
    if path.is_dir():
        shutil.copytree(path, into, dirs_exist_ok=True, symlinks=False)
    else:
        shutil.copy2(path, into / path.name)


def summary(results: dict) -> str:
    """The score, and each test below full marks, one line each."""
    lines = [f"score {results.get('score', 0):g} / {results.get('max_score', 0):g}"]
    for test in results.get("tests", []):
        if test["score"] < test["max_score"]:
            first = (test.get("output") or "").strip().splitlines()[:1]
            lines.append(f"  {test['name']}: {test['score']:g} / {test['max_score']:g}"
                         + (f"  {first[0][:150]}" if first else ""))
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m autograder.distribute.gradescope.check",
                                     description=__doc__.split("\n\n")[0],
                                     epilog="make gradescope-check SUBMISSION=PATH runs this.")
    parser.add_argument("submission", type=Path, metavar="PATH",
                        help="what the student uploads: a notebook, a .py, or a folder of them")
    parser.add_argument("--zip", type=Path, metavar="ZIP",
                        help="an autograder.zip (default: build one now, as make gradescope)")
    parser.add_argument("--results", type=Path, default=DEFAULT_RESULTS, metavar="FILE",
                        help=f"where results.json goes (default {DEFAULT_RESULTS.relative_to(build.REPO)})")
    args = parser.parse_args(argv)
    if not args.submission.exists():
        parser.error(f"PATH: no such file or folder: {args.submission}")
    if args.zip is not None and not zipfile.is_zipfile(args.zip):
        parser.error(f"--zip: not a zip file: {args.zip}")
    with tempfile.TemporaryDirectory(prefix="kin-gradescope-check-") as folder:
        zip_path = args.zip or build.build(Path(folder) / "zip", course_data=build.cli_course_rigs())
        root = unpack(zip_path, Path(folder) / "autograder")
        _copy_submission(args.submission, root / "submission")
        done = run_autograder(root, capture=False)
        produced = root / "results" / "results.json"
        if not produced.is_file():
            print(f"gradescope-check: run_autograder exited with {done.returncode} and wrote no "
                  "results.json: Gradescope would record no score", file=sys.stderr)
            return done.returncode or 1
        args.results.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(produced, args.results)
    print(f"gradescope-check: {args.results}\n" + summary(json.loads(args.results.read_text())))
    return done.returncode


if __name__ == "__main__":
    sys.exit(main())
