"""Build the workbook's notebooks from their text sources.

    python notebooks/build.py          # writes notebooks/source/*.ipynb and notebooks/demo/{demo,lecture}.ipynb
    python notebooks/build.py --check  # exit 1 if a committed notebook is stale

Each notebook is written as a plain text file in ``notebooks/text/`` (easy
to review), made of cells that start with a line ``%% KIND [ARGS]``:

``%% md``                     a markdown cell
``%% code``                   a code cell (read-only for nbgrader)
``%% answer NAME``            the answer cell of assignment function NAME:
                              ``@student``, the signature and docstring of the
                              spec, and the reference's body as the solution
                              (between nbgrader's solution markers)
``%% check NAME``             the visible check of NAME (kinlib.checks)
``%% tests NAME``             the autograded cell of NAME: the grader's cases,
                              hidden from students, worth the function's points
``%% question ID POINTS``     a question answered in markdown (graded by hand);
                              the text after the marker is the model answer

The answer's body comes from ``autograder/reference/NAME.py`` at build time,
so the reference is written once. The built notebooks have no outputs.
"""
from __future__ import annotations

import ast
import inspect
import re
import sys
import textwrap
from pathlib import Path

import nbformat

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))

from autograder.nbgrader_tests import test_cell_source  # noqa: E402
from autograder.cases import BONUS_POINTS, POINTS  # noqa: E402
from kinlib import assignment  # noqa: E402

TEXT, SOURCE = HERE / "text", HERE / "source"
LECTURER = ("demo", "lecture")      # stems built into notebooks/demo/: the lecturer's, not the workbook
BONUS = ("08-beyond-gradient-descent",)   # built into notebooks/bonus/: nbgrader's second assignment
MARKER = re.compile(r"^%% (md|code|answer|check|tests|question)\b ?(.*)$")


def _nbgrader(cell, grade_id, *, solution=False, grade=False, locked=False, points=None):
    cell.metadata["nbgrader"] = {"grade": grade, "solution": solution, "locked": locked,
                                 "grade_id": grade_id, "schema_version": 3}
    if points is not None:
        cell.metadata["nbgrader"]["points"] = points
    return cell


def reference_body(name: str) -> str:
    """The body of the reference function, with its module's helpers nested in it."""
    source = (REPO / "autograder" / "reference" / f"{name}.py").read_text()
    tree = ast.parse(source)
    lines = source.splitlines()
    helpers, body = [], None
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and node.name == name:
            start = node.body[0].lineno
            body = textwrap.dedent("\n".join(lines[start - 1:node.end_lineno]))
        elif isinstance(node, ast.FunctionDef):
            helpers.append(textwrap.dedent("\n".join(lines[node.lineno - 1:node.end_lineno])))
        elif isinstance(node, ast.Assign):
            helpers.append("\n".join(lines[node.lineno - 1:node.end_lineno]))
    return "\n\n".join(helpers + [body])


def answer_source(name: str) -> str:
    stub = getattr(assignment, name)
    signature = f"def {name}{inspect.signature(stub)}:"
    docstring = textwrap.indent(f'"""{inspect.getdoc(stub)}\n"""', "    ")
    body = textwrap.indent(reference_body(name), "    ")
    return (f"@student\n{signature}\n{docstring}\n"
            f"    ### BEGIN SOLUTION\n{body}\n    ### END SOLUTION")


def check_source(name: str) -> str:
    return f"check({name!r})  # the visible cases; the grader has more"


def cells_of(text: str, notebook: str):
    cells, kind, args, lines = [], None, "", []

    def flush():
        if kind is None:
            return
        content = "\n".join(lines).strip("\n")
        number = len(cells)
        if kind == "md":
            cells.append(nbformat.v4.new_markdown_cell(content))
        elif kind == "code":
            cells.append(_nbgrader(nbformat.v4.new_code_cell(content), f"{notebook}-{number}",
                                   locked=True))
        elif kind == "answer":
            cells.append(_nbgrader(nbformat.v4.new_code_cell(answer_source(args)),
                                   f"answer-{args}", solution=True))
        elif kind == "check":
            cells.append(_nbgrader(nbformat.v4.new_code_cell(check_source(args)),
                                   f"check-{args}", locked=True))
        elif kind == "tests":
            # a bonus function's cell is "bonus-NAME": not among the ten "tests-" cells
            bonus = args in BONUS_POINTS
            cells.append(_nbgrader(nbformat.v4.new_code_cell(test_cell_source(args)),
                                   f"{'bonus' if bonus else 'tests'}-{args}", grade=True, locked=True,
                                   points=BONUS_POINTS[args] if bonus else POINTS[args]))
        elif kind == "question":
            grade_id, points = args.split()
            cells.append(_nbgrader(nbformat.v4.new_markdown_cell(content), grade_id,
                                   solution=True, grade=True, points=float(points)))

    for line in text.splitlines():
        match = MARKER.match(line)
        if match:
            flush()
            kind, args, lines = match.group(1), match.group(2).strip(), []
        else:
            lines.append(line)
    flush()
    return cells


def build(path: Path):
    notebook = nbformat.v4.new_notebook()
    notebook.cells = cells_of(path.read_text(), path.stem)
    for number, cell in enumerate(notebook.cells):  # stable ids: rebuilding changes nothing
        cell.id = f"cell-{number:02d}"
    notebook.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3 (ipykernel)",
                                       "language": "python"}
    notebook.metadata["language_info"] = {"name": "python"}
    return notebook


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    SOURCE.mkdir(exist_ok=True)
    stale = []
    for path in sorted(TEXT.glob("*.txt")):
        # The lecturer's notebooks (demo.txt, lecture.txt) go to notebooks/demo/, the workbook to source/.
        folder = HERE / "demo" if path.stem in LECTURER else SOURCE
        folder = HERE / "bonus" if path.stem in BONUS else folder
        folder.mkdir(exist_ok=True)
        target = folder / f"{path.stem}.ipynb"
        text = nbformat.writes(build(path)) + "\n"
        if "--check" in argv:
            if not target.is_file() or target.read_text() != text:
                stale.append(target.name)
        else:
            target.write_text(text)
    if stale:
        print("stale notebooks (run python notebooks/build.py):", ", ".join(stale))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
