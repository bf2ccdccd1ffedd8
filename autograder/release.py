"""make release: the student bundle, built by nbgrader, with no solution in it.

    python -m autograder.release --out build/release

1. ``nbgrader generate_assignment`` on the workbook's source notebooks (in a
   throw-away course folder) strips the solutions and the hidden tests; the
   bonus notebook (``notebooks/bonus/``) is a second assignment, ``bonus``,
   released into ``notebooks/bonus/`` so the workbook's own 100 points and
   notebooks stay as they are.
2. The bundle gets the released notebooks, ``kinlib``, ``data/``, and the
   student's own README, pyproject.toml, environment.yml and Makefile
   (``autograder/release_files/``). ``autograder`` is never copied.
3. ``find_solutions`` scans every file of the bundle for lines of the
   reference solutions and for nbgrader's solution and hidden-test markers;
   the build fails if it finds any.
"""
from __future__ import annotations

import argparse
import ast
import json
import shutil
import sys
import tempfile
from pathlib import Path

from kinlib.assignment import ALL_FUNCTION_NAMES

from .nbgrader_course import run_nbgrader, write_course_config

REPO = Path(__file__).resolve().parents[1]
ASSIGNMENT = "workbook"
BONUS_ASSIGNMENT = "bonus"
STUDENT_FILES = Path(__file__).with_name("release_files")
MARKERS = ("BEGIN SOLUTION", "END SOLUTION", "BEGIN HIDDEN TESTS", "nbgrader_tests")
WINDOW = 3   # consecutive lines of a reference solution that count as a leak
IGNORED = shutil.ignore_patterns("__pycache__", "*.pyc", ".ipynb_checkpoints", "my-answers")


def _statement_lines(text: str) -> list[str]:
    """Non-blank, non-comment lines, stripped: what code is made of."""
    return [line.strip() for line in text.splitlines()
            if line.strip() and not line.strip().startswith(("#", '"""'))]


def solution_fingerprints(window: int = WINDOW) -> set[tuple[str, ...]]:
    """Every run of ``window`` consecutive lines of a reference function's body.

    A single line (``A = np.asarray(A, dtype=float)``) says nothing; three
    lines of a solution in a row do.
    """
    runs = set()
    for name in ALL_FUNCTION_NAMES:
        source = (REPO / "autograder" / "reference" / f"{name}.py").read_text()
        for node in ast.walk(ast.parse(source)):
            if isinstance(node, ast.FunctionDef):
                body = node.body[1:] if ast.get_docstring(node) else node.body
                lines = _statement_lines("\n".join(ast.get_source_segment(source, s) for s in body))
                runs.update(tuple(lines[k:k + window]) for k in range(len(lines) - window + 1))
    return runs


def _texts(path: Path) -> list[str]:
    """The text of a file; for a notebook, the source of each cell."""
    text = path.read_text(encoding="utf-8")
    if path.suffix == ".ipynb":
        cells = json.loads(text).get("cells", [])
        return [c["source"] if isinstance(c["source"], str) else "".join(c["source"]) for c in cells]
    return [text]


def find_solutions(folder: Path) -> list[str]:
    """``file: what`` for every run of solution lines or marker found under ``folder``."""
    fingerprints = solution_fingerprints()
    found = []
    for path in sorted(folder.rglob("*")):
        if not path.is_file() or path.suffix in (".ply", ".dmat"):
            continue
        relative = path.relative_to(folder)
        if "autograder" in relative.parts:
            found.append(f"{relative}: part of autograder")
        try:
            texts = _texts(path)
        except (UnicodeDecodeError, ValueError):
            continue
        for text in texts:
            for marker in MARKERS:
                if marker in text:
                    found.append(f"{relative}: contains {marker!r}")
            lines = _statement_lines(text)
            for k in range(len(lines) - WINDOW + 1):
                if tuple(lines[k:k + WINDOW]) in fingerprints:
                    found.append(f"{relative}: contains the solution lines {lines[k:k + WINDOW]}")
    return found


def build_release(out: Path) -> Path:
    """Write the student bundle to ``out`` (replacing it); returns ``out``."""
    out = Path(out)
    with tempfile.TemporaryDirectory(prefix="kin-release-") as folder:
        root = Path(folder)
        write_course_config(root, "kinematics-workbook")
        for assignment, notebooks in ((ASSIGNMENT, "source"), (BONUS_ASSIGNMENT, "bonus")):
            source = root / "source" / assignment
            source.mkdir(parents=True)
            for notebook in sorted((REPO / "notebooks" / notebooks).glob("*.ipynb")):
                shutil.copy(notebook, source / notebook.name)
            run_nbgrader(["generate_assignment", assignment, "--force"], root)
        if out.exists():
            shutil.rmtree(out)
        shutil.copytree(root / "release" / ASSIGNMENT, out / "notebooks", ignore=IGNORED)
        shutil.copytree(root / "release" / BONUS_ASSIGNMENT, out / "notebooks" / "bonus",
                        ignore=IGNORED)
    shutil.copytree(REPO / "kinlib", out / "kinlib", ignore=IGNORED)
    shutil.copytree(REPO / "data", out / "data", ignore=IGNORED)
    for name in ("README.md", "pyproject.toml", "environment.yml", "Makefile"):
        shutil.copy(STUDENT_FILES / name, out / name)
    problems = find_solutions(out)
    if problems:
        raise RuntimeError("the release contains solution material:\n" + "\n".join(problems))
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m autograder.release", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=REPO / "build" / "release")
    args = parser.parse_args(argv)
    out = build_release(args.out)
    print(f"wrote the student release to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
