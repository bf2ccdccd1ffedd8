"""Pre-flight before ``nbgrader autograde``: no student is dropped by a notebook nbgrader cannot take.

    python -m autograder course preflight [--assignment workbook]     (in the course folder)

nbgrader 0.9 drops a student's whole assignment ("Removing failed assignment")
for one notebook it cannot read or whose cells do not match the gradebook.
``preflight(root)`` checks every notebook under ``submitted/<student>/<assignment>/``
against the release (``release/<assignment>/``) first:

* **damaged** (not a valid notebook): rebuilt from the released notebook with the
  student's answers from ``my-answers/NAME.py``;
* **an older release** (other grade ids): mapped onto the current notebook;
* both keep the original as ``NAME.ipynb.original`` and add a note the student's
  feedback shows;
* **nothing to recover**: the folder is set aside as ``<assignment>.not-autograded``
  with ``PREFLIGHT.txt`` saying why.

``preflight.csv`` lists (and it prints) everything done; a second run changes nothing.
Design notes: docs/internals.md, section autograder/distribute/preflight.py.
"""
from __future__ import annotations

import argparse
import ast
import copy
import json
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import nbformat

from kinlib.assignment import ALL_FUNCTION_NAMES

from .release import ASSIGNMENT
from ..grader.spreadsheet import csv_text
from ..grader.submission import ANSWERS_FOLDER

ORIGINAL_SUFFIX = ".original"          # 05-skinning.ipynb -> 05-skinning.ipynb.original
NOT_AUTOGRADED_SUFFIX = ".not-autograded"
WHY_FILE = "PREFLIGHT.txt"
REPORT = "preflight.csv"
NOTE_ID = "preflight-note"
REBUILT, MAPPED, NOT_AUTOGRADED = "rebuilt from my-answers/", "mapped onto the current release", \
    "not autograded"


@dataclass
class Finding:
    """One row of preflight.csv."""
    student: str
    notebook: str        # "05-skinning.ipynb" ("" for a whole student)
    action: str          # REBUILT, MAPPED or NOT_AUTOGRADED
    why: str
    kept: str            # where the original is now


# ---- reading and checking one notebook ---------------------------------------------

def _ends_early(text: str, error: json.JSONDecodeError) -> bool:
    """Whether the JSON text stops before it is complete (cut off in transit): the parser
    ran out of text, inside a string, or in the middle of a literal or number."""
    rest = text[error.pos:].strip()
    return (not rest or error.msg.startswith("Unterminated string")
            or any(literal.startswith(rest) for literal in ("true", "false", "null"))
            or re.fullmatch(r"-?[0-9.eE+-]*", rest) is not None)


def damage(path: Path) -> tuple[str, dict | None]:
    """``("", notebook)`` if ``path`` is a valid nbformat-4 notebook, else ``(why, None)``,
    ``why`` naming what broke it: "truncated JSON at byte N", "invalid JSON at byte N (...)",
    "not valid nbformat (...)"."""
    data = path.read_bytes()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        if error.reason == "unexpected end of data":   # cut inside a character
            return f"truncated JSON at byte {len(data)}", None
        return f"not UTF-8 text at byte {error.start}", None
    try:
        raw = json.loads(text)
    except json.JSONDecodeError as error:
        if _ends_early(text, error):
            return f"truncated JSON at byte {len(data)}", None   # it ends before it is complete
        return f"invalid JSON at byte {len(text[:error.pos].encode('utf-8'))} ({error.msg})", None
    except RecursionError:
        return "JSON nested too deeply", None
    if not isinstance(raw, dict):
        return "not a notebook (its JSON is no object)", None
    try:
        notebook = nbformat.reads(text, as_version=4)
        nbformat.validate(notebook)
    except Exception as error:  # noqa: BLE001 - nbformat raises many kinds for a bad file
        return f"not valid nbformat ({type(error).__name__}: {str(error).splitlines()[0][:200]})", None
    return "", notebook


def _nbgrader(cell) -> dict:
    value = cell.get("metadata", {}).get("nbgrader")
    return value if isinstance(value, dict) else {}


def grade_ids(notebook) -> list[str]:
    """The grade ids of a notebook's nbgrader cells, in order."""
    return [_nbgrader(c)["grade_id"] for c in notebook.cells if isinstance(_nbgrader(c).get("grade_id"), str)]


def answer_functions(release) -> list[str]:
    """The assignment functions whose answer cells (``answer-NAME``) a released notebook has."""
    return [grade_id[len("answer-"):] for grade_id in grade_ids(release)
            if grade_id.startswith("answer-") and grade_id[len("answer-"):] in ALL_FUNCTION_NAMES]


# ---- rebuilding -----------------------------------------------------------------------

def _student_definitions(source: str) -> list[str]:
    """Names of the top-level functions decorated with ``@student`` in a cell's source."""
    try:
        tree = ast.parse("\n".join("" if line.lstrip().startswith(("%", "!")) else line
                                   for line in source.splitlines()))
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        return []

    def is_student(decorator):
        target = decorator.func if isinstance(decorator, ast.Call) else decorator
        return getattr(target, "id", getattr(target, "attr", None)) == "student"
    return [node.name for node in tree.body if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
            and any(is_student(d) for d in node.decorator_list)]


def answer_cell_from_my_answers(text: str, name: str) -> str | None:
    """An answer cell made of ``my-answers/NAME.py`` (which ``@student`` saved without its
    decorator): the same text with ``@student`` put back above ``def NAME``; None if the
    file does not define ``NAME`` at top level or does not parse."""
    try:
        tree = ast.parse(text)
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        return None
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.name == name:
            lines = text.splitlines()
            first = node.decorator_list[0].lineno if node.decorator_list else node.lineno
            return "\n".join(lines[:first - 1] + ["@student"] + lines[first - 1:]).rstrip() + "\n"
    return None


def _note(text: str):
    """The first cell of a rebuilt notebook: what happened, for the student's feedback."""
    cell = nbformat.v4.new_markdown_cell(f"**Grading note.** {text}")
    cell.id = NOTE_ID
    return cell


def _earlier(notebook) -> dict | None:
    """What an earlier pre-flight recorded in a notebook it rebuilt (``metadata.preflight``)."""
    first = notebook.cells[0] if notebook.cells else None
    record = first.metadata.get("preflight") if first is not None and first.get("id") == NOTE_ID else None
    return record if isinstance(record, dict) else None


def _write(notebook, path: Path, finding: "Finding"):
    """Keep the original, write the rebuilt notebook, record the finding in its note."""
    finding.kept = str(_keep(path))
    notebook.cells[0].metadata["preflight"] = {"action": finding.action, "why": finding.why,
                                               "kept": finding.kept}
    nbformat.write(notebook, path)


def rebuild_from_my_answers(release, answers_folder: Path, note: str) -> tuple[object, list[str]]:
    """The released notebook with each answer cell replaced by ``my-answers/NAME.py`` where
    that file defines NAME, and ``note`` first; returns it and the functions recovered."""
    notebook, recovered = copy.deepcopy(release), []
    for cell in notebook.cells:
        grade_id = _nbgrader(cell).get("grade_id", "")
        name = grade_id[len("answer-"):] if grade_id.startswith("answer-") else None
        path = answers_folder / f"{name}.py"
        if name in ALL_FUNCTION_NAMES and path.is_file():
            try:
                source = answer_cell_from_my_answers(path.read_text(encoding="utf-8"), name)
            except (OSError, UnicodeDecodeError):
                source = None
            if source is not None:
                cell.source = source
                recovered.append(name)
    notebook.cells.insert(0, _note(note))
    return notebook, recovered


def map_onto_release(old, release, note: str) -> tuple[object, list[str]]:
    """The released notebook with the student's answers of an older release's copy
    ``old`` moved in: each answer cell ``answer-NAME`` gets the old cell that defines
    ``@student def NAME`` (else the old cell of that grade id), each hand-graded markdown
    answer the old cell of its question id; ``note`` first. Returns it and what moved."""
    by_function, by_id = {}, {}
    for cell in old.cells:
        for name in _student_definitions(cell.source) if cell.cell_type == "code" else []:
            by_function[name] = cell.source
        grade_id = _nbgrader(cell).get("grade_id")
        if isinstance(grade_id, str):
            by_id.setdefault(grade_id, cell)
    notebook, moved = copy.deepcopy(release), []
    for cell in notebook.cells:
        meta = _nbgrader(cell)
        grade_id = meta.get("grade_id", "")
        if cell.cell_type == "code" and grade_id.startswith("answer-"):
            name = grade_id[len("answer-"):]
            old_cell = by_id.get(grade_id)
            source = by_function.get(name, old_cell.source if old_cell is not None
                                     and old_cell.cell_type == "code" else None)
            if source is not None:
                cell.source = source
                moved.append(name)
        elif cell.cell_type == "markdown" and meta.get("solution") and grade_id in by_id \
                and by_id[grade_id].cell_type == "markdown":
            cell.source = by_id[grade_id].source
            moved.append(grade_id)
    notebook.cells.insert(0, _note(note))
    return notebook, moved


def _keep(path: Path) -> Path:
    """Rename ``path`` out of nbgrader's way (``NAME.ipynb.original``, ``-2`` ... if taken)."""
    target, number = path.with_name(path.name + ORIGINAL_SUFFIX), 2
    while target.exists():
        target, number = path.with_name(f"{path.name}{ORIGINAL_SUFFIX}-{number}"), number + 1
    path.rename(target)
    return target


def _number(notebook_name: str) -> str:
    return notebook_name.split("-", 1)[0]


# ---- a whole course --------------------------------------------------------------------

def check_submission(folder: Path, releases: dict, student: str) -> list[Finding]:
    """Check (and repair) one student's ``submitted/<student>/<assignment>/`` folder against
    ``releases`` (``{notebook file name: released notebook}``); see the module's docstring.
    Every notebook is checked before any is changed: a student with one notebook that
    cannot be recovered gets one NOT_AUTOGRADED finding and nothing is rewritten."""
    answers, checked = folder / ANSWERS_FOLDER, []
    for name, release in releases.items():
        path = folder / name
        if path.is_file():   # a missing notebook: nbgrader grades it 0, nothing to repair
            checked.append((name, release, path, *damage(path)))
    for name, release, path, why, _ in checked:
        functions = answer_functions(release)
        if why and functions and not any((answers / f"{f}.py").is_file() for f in functions):
            return [Finding(student, name, NOT_AUTOGRADED,
                            f"notebook {_number(name)} could not be read ({why}) and "
                            f"{ANSWERS_FOLDER}/ has none of its answers ({', '.join(functions)})", "")]
    findings = []
    for name, release, path, why, notebook in checked:
        earlier = None if why else _earlier(notebook)
        if why:
            note = f"notebook {_number(name)} could not be read ({why}): graded from {ANSWERS_FOLDER}/"
            findings.append(Finding(student, name, REBUILT, note, ""))
            _write(rebuild_from_my_answers(release, answers, note)[0], path, findings[-1])
        elif earlier is not None:   # rebuilt by an earlier pre-flight: listed again, left as it is
            findings.append(Finding(student, name, str(earlier.get("action", "")),
                                    str(earlier.get("why", "")), str(earlier.get("kept", ""))))
        elif grade_ids(notebook) != grade_ids(release):
            note = (f"notebook {_number(name)} was a copy of an older release: your answers were moved "
                    "into the current one by function and question")
            findings.append(Finding(student, name, MAPPED, note, ""))
            _write(map_onto_release(notebook, release, note)[0], path, findings[-1])
    return findings


def _set_aside(folder: Path, finding: Finding) -> Path:
    """Rename a student's assignment folder ``<assignment>.not-autograded`` (nbgrader then
    does not see it), with ``WHY_FILE`` ("notebook<TAB>why") in it."""
    aside = folder.with_name(folder.name + NOT_AUTOGRADED_SUFFIX)
    if aside.exists():   # set aside before, handed in again: keep both
        aside = _keep(aside)
        aside = folder.with_name(folder.name + NOT_AUTOGRADED_SUFFIX)
    folder.rename(aside)
    (aside / WHY_FILE).write_text(f"{finding.notebook}\t{finding.why}\n", encoding="utf-8")
    finding.kept = str(aside)
    return aside


def preflight(root, assignment: str = ASSIGNMENT) -> list[Finding]:
    """Check every submission of ``assignment`` in the course ``root``, repair what can be
    repaired, set aside what cannot, write ``root/preflight.csv``; returns its rows
    (students set aside earlier included)."""
    root = Path(root)
    release_folder = root / "release" / assignment
    releases = {path.name: nbformat.read(path, as_version=4)
                for path in sorted(release_folder.glob("*.ipynb"))}
    if not releases:
        raise FileNotFoundError(f"{release_folder}: no released notebooks (run nbgrader "
                                f"generate_assignment {assignment} first)")
    findings = []
    for student in sorted(p for p in (root / "submitted").glob("*") if p.is_dir()):
        folder = student / assignment
        if folder.is_dir():
            found = check_submission(folder, releases, student.name)
            if found and found[0].action == NOT_AUTOGRADED:   # out of nbgrader's way, kept whole
                _set_aside(folder, found[0])
            findings += found
        aside = folder.with_name(assignment + NOT_AUTOGRADED_SUFFIX)
        if aside.is_dir() and not folder.is_dir() and (aside / WHY_FILE).is_file() \
                and not any(f.student == student.name for f in findings):   # set aside earlier
            notebook, _, why = (aside / WHY_FILE).read_text(encoding="utf-8").strip().partition("\t")
            findings.append(Finding(student.name, notebook, NOT_AUTOGRADED, why, str(aside)))
    rows = [["student", "notebook", "action", "why", "original kept as"]]
    rows += [[f.student, f.notebook, f.action, f.why, f.kept] for f in findings]
    (root / REPORT).write_text(csv_text(rows), encoding="utf-8")   # no cell runs as a formula
    return findings


def table(findings: list[Finding]) -> str:
    """What preflight did, as the TA reads it."""
    if not findings:
        return "pre-flight: every submitted notebook is readable and of the current release"
    return "\n".join(f"{f.student}: {f.notebook or 'whole submission'}: {f.action}: {f.why}"
                     for f in findings)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m autograder course preflight", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--assignment", default=ASSIGNMENT,
                        help=f"nbgrader's assignment id (default {ASSIGNMENT})")
    parser.add_argument("--course", type=Path, default=Path.cwd(), metavar="DIR",
                        help="the course folder (default: this one)")
    args = parser.parse_args(argv)
    try:
        findings = preflight(args.course, args.assignment)
    except (FileNotFoundError, OSError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    print(table(findings))
    print(f"wrote {args.course / REPORT}")
    return 0
