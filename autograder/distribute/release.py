"""make release: the student bundle, built by nbgrader, with no solution in it.

    python -m autograder.distribute.release --out build/release [--course-data DIR]

``build_release(out)``:

1. runs ``nbgrader generate_assignment`` on the workbook's source notebooks and
   the bonus notebook (assignments ``workbook`` and ``bonus``) to strip the
   solutions; the test cells are released unchanged (``changed_test_cells``);
2. copies the released notebooks, ``kinlib``, ``data/`` and every file of
   ``autograder/distribute/release_files/`` (never ``autograder``);
3. fails if ``find_solutions`` finds lines of the reference or nbgrader's markers
   (``MARKERS``) in the bundle, or ``find_answers_by_behaviour`` finds a public
   function of its ``kinlib`` that passes an assignment function's visible cases;
4. with ``--course-data DIR`` (default ``$COURSE_DATA``) copies the course's rigs
   into ``course-data/`` after checking them (``validated_course_rigs``).
Design notes: docs/internals.md, section autograder/distribute/release.py.
"""
from __future__ import annotations

import argparse
import ast
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from kinlib import RigError, read_rig
from kinlib.assignment import ALL_FUNCTION_NAMES
from kinlib.course_data import COURSE_RIGS, RELEASE_COURSE_DATA

from ..grader.assignment_names import ASSIGNMENT, BONUS_ASSIGNMENT
from .nbgrader_course import run_nbgrader, write_course_config

REPO = Path(__file__).resolve().parents[2]
STUDENT_FILES = Path(__file__).with_name("release_files")
STUDENT_LOCK = REPO / "requirements" / "student-accounts.txt"   # the students' Python: course, hub image
MARKERS = ("BEGIN SOLUTION", "END SOLUTION", "BEGIN HIDDEN TESTS", "nbgrader_checks")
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


def _code_grade_cells(path: Path) -> dict[str, str]:
    """``{grade id: source}`` of the autograded code cells (the test cells) of a notebook."""
    cells = {}
    for cell in json.loads(path.read_text(encoding="utf-8")).get("cells", []):
        nbgrader = cell.get("metadata", {}).get("nbgrader", {})
        if cell.get("cell_type") == "code" and nbgrader.get("grade") and "grade_id" in nbgrader:
            source = cell["source"]
            cells[nbgrader["grade_id"]] = source if isinstance(source, str) else "".join(source)
    return cells


def changed_test_cells(released: Path, source: Path) -> list[str]:
    """``notebook: grade id`` for every test cell of ``released`` that differs from ``source``.

    nbgrader stores a test cell's checksum at ``generate_assignment`` before it
    strips a ``### BEGIN HIDDEN TESTS`` part; a released cell that is not its
    source cell exactly can then never match, and ``nbgrader autograde`` warns
    "checksum has changed" for every student, untouched notebooks too. The
    workbook's test cells carry no hidden part (``nbgrader_test_cells``), so
    the release keeps them as they are.
    """
    changed = []
    for path in sorted(Path(released).glob("*.ipynb")):
        theirs = _code_grade_cells(Path(source) / path.name)
        for grade_id, text in _code_grade_cells(path).items():
            if theirs.get(grade_id) != text:
                changed.append(f"{path.name}: {grade_id}")
    return changed


BEHAVIOUR_SCAN = r"""
import importlib, inspect, json, pkgutil, sys, tempfile, os
import kinlib
from kinlib import checks
os.chdir(tempfile.mkdtemp())   # whatever a helper writes lands here
cases, found = checks._all_cases(), []
for info in pkgutil.walk_packages(kinlib.__path__, "kinlib."):
    if info.name.startswith("kinlib.assignment"):
        continue
    try:
        module = importlib.import_module(info.name)
    except Exception:
        continue
    for attribute, value in sorted(vars(module).items()):
        if attribute.startswith("_") or not inspect.isfunction(value) \
                or value.__module__ != info.name:
            continue
        try:
            parameters = list(inspect.signature(value).parameters.values())
        except (TypeError, ValueError):
            continue
        positional = [q for q in parameters if q.kind in (q.POSITIONAL_ONLY, q.POSITIONAL_OR_KEYWORD)]
        required = [q for q in positional if q.default is q.empty]
        for name, name_cases in cases.items():
            if not all(len(required) <= len(c["args"]) <= len(positional) for c in name_cases):
                continue
            try:
                passed = all(checks._run(name, case, value) is None for case in name_cases)
            except BaseException:
                passed = False
            if passed:
                found.append(f"{info.name}.{attribute} passes every visible case of {name}")
print(json.dumps(found))
"""


def find_answers_by_behaviour(bundle: Path) -> list[str]:
    """Public functions of the bundle's kinlib that pass all visible cases of an
    assignment function (run with the bundle's kinlib, in a child process)."""
    env = {**os.environ, "PYTHONPATH": str(Path(bundle)), "MPLBACKEND": "Agg"}
    env.pop("KINLIB_ANSWERS", None)
    done = subprocess.run([sys.executable, "-c", BEHAVIOUR_SCAN], capture_output=True, text=True,
                          env=env, cwd=Path(bundle), timeout=900)
    if done.returncode != 0:
        raise RuntimeError(f"the behaviour scan of {bundle} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def validated_course_rigs(folder) -> Path:
    """``folder`` if it holds every course rig (``COURSE_RIGS``) as ``read_rig`` reads them.

    Parameters
    ----------
    folder : str or Path
        The folder given as ``--course-data`` (``make release COURSE_DATA=...``).

    Returns
    -------
    Path
        The folder, resolved.

    Raises
    ------
    ValueError
        Naming the folder and what is wrong: not a folder, a rig's ``.json``
        missing, or a rig file ``read_rig`` refuses (its own message).
    """
    given = Path(folder).expanduser()
    what = f"course data {str(given)!r} (--course-data / COURSE_DATA)"
    if not given.is_dir():
        raise ValueError(f"{what} is not a folder: give the folder that holds the course's rigs "
                         f"({', '.join(name + '.json' for name in COURSE_RIGS)} and their meshes)")
    missing = [f"{name}.json" for name in COURSE_RIGS if not (given / f"{name}.json").is_file()]
    if missing:
        raise ValueError(f"{what} has no {', '.join(missing)}: it must hold every course rig "
                         f"({', '.join(COURSE_RIGS)})")
    for name in COURSE_RIGS:
        try:   # the hand has no weights file in the course's snapshot: optional
            read_rig(given / f"{name}.json", weights="optional")
        except RigError as error:
            raise ValueError(f"{what}: {error}") from error
    return given.resolve()


def bundle_course_rigs(folder: Path, out: Path) -> list[str]:
    """Copy the regular, non-hidden files of ``folder`` into ``out/course-data`` (mode 644);
    returns their names."""
    target = out / RELEASE_COURSE_DATA.name
    target.mkdir()
    names = []
    for path in sorted(folder.iterdir()):
        if path.is_file() and not path.name.startswith("."):
            shutil.copyfile(path, target / path.name)   # not the source's mode (read-only there)
            os.chmod(target / path.name, 0o644)
            names.append(path.name)
    return names


def build_release(out: Path, course_data=None) -> Path:
    """Write the student bundle to ``out`` (replacing it); returns ``out``.

    Parameters
    ----------
    out : Path
        The bundle's folder (removed first if it exists).
    course_data : str or Path or None
        A folder with the course's rigs to bundle as ``out/course-data``
        (``validated_course_rigs``); None bundles none.

    Returns
    -------
    Path
        ``out``.
    """
    out = Path(out)
    course_data = None if course_data is None else validated_course_rigs(course_data)
    with tempfile.TemporaryDirectory(prefix="kin-release-") as folder:
        root = Path(folder)
        write_course_config(root, "kinematics-workbook")
        for assignment, notebooks in ((ASSIGNMENT, "source"), (BONUS_ASSIGNMENT, "bonus")):
            source = root / "source" / assignment
            source.mkdir(parents=True)
            for notebook in sorted((REPO / "notebooks" / notebooks).glob("*.ipynb")):
                shutil.copy(notebook, source / notebook.name)
            run_nbgrader(["generate_assignment", assignment, "--force"], root)
            changed = changed_test_cells(root / "release" / assignment, source)
            if changed:
                raise RuntimeError("nbgrader changed these test cells in the release (a hidden "
                                   "part?), so every autograde would warn that their checksum "
                                   "changed:\n" + "\n".join(changed))
        if out.exists():
            shutil.rmtree(out)
        shutil.copytree(root / "release" / ASSIGNMENT, out / "notebooks", ignore=IGNORED)
        shutil.copytree(root / "release" / BONUS_ASSIGNMENT, out / "notebooks" / "bonus",
                        ignore=IGNORED)
    shutil.copytree(REPO / "kinlib", out / "kinlib", ignore=IGNORED)
    shutil.copytree(REPO / "data", out / "data", ignore=IGNORED)
    for path in sorted(STUDENT_FILES.iterdir()):   # README, pyproject, environment, Makefile, lock
        if path.is_file() and not path.name.startswith("."):
            shutil.copy(path, out / path.name)
    if course_data is not None:
        bundle_course_rigs(course_data, out)
    problems = find_solutions(out) + find_answers_by_behaviour(out)
    if problems:
        raise RuntimeError("the release contains solution material:\n" + "\n".join(problems))
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m autograder.distribute.release", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=REPO / "build" / "release")
    parser.add_argument("--course-data", metavar="DIR", default=os.environ.get("COURSE_DATA") or None,
                        help="bundle the course's rigs in DIR as course-data/ (default: $COURSE_DATA, "
                             "set by `make release COURSE_DATA=DIR`; none when unset). Only where the "
                             "course allows handing them to students")
    args = parser.parse_args(argv)
    try:
        course_data = None if args.course_data is None else validated_course_rigs(args.course_data)
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    out = build_release(args.out, course_data)
    print(f"wrote the student release to {out}; course rigs: "
          + (f"bundled from {course_data} into {out / RELEASE_COURSE_DATA.name}" if course_data
             else "not bundled (make release COURSE_DATA=DIR bundles them)"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
