"""Build the workbook's notebooks from their text sources.

    python notebooks/build.py          # writes notebooks/source/*.ipynb and notebooks/demo/{demo,lecture}.ipynb
    python notebooks/build.py --check  # exit 1 if a committed notebook is stale

Each notebook is a plain text file in ``notebooks/text/`` (easy to review),
made of cells that start with a line ``%% KIND [ARGS]``: ``%% md``, ``%% code``,
``%% answer NAME`` (the spec's signature and docstring, the reference's body
as the solution), ``%% check NAME`` (the visible check), ``%% tests NAME``
(the autograded cell), ``%% question ID POINTS`` (graded by hand; ``bonus-``
IDs in the bonus notebook). The cells themselves come from
``autograder.grader.workbook_cells``. The built notebooks have no outputs.
Design notes: docs/internals.md, section notebooks/build.py.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

import nbformat

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))

from autograder.grader import workbook_cells as cell  # noqa: E402

TEXT, SOURCE = HERE / "text", HERE / "source"
LECTURER = ("demo", "lecture")      # stems built into notebooks/demo/: the lecturer's, not the workbook
BONUS = ("08-beyond-gradient-descent",)   # built into notebooks/bonus/: nbgrader's second assignment
MARKER = re.compile(r"^%% (md|code|answer|check|tests|question)\b ?(.*)$")


def cells_of(text: str, notebook: str):
    cells, kind, args, lines = [], None, "", []

    def flush():
        if kind is None:
            return
        content = "\n".join(lines).strip("\n")
        if kind == "md":
            cells.append(nbformat.v4.new_markdown_cell(content))
        elif kind == "code":
            cells.append(cell.code_cell(content, f"{notebook}-{len(cells)}"))
        elif kind == "answer":
            cells.append(cell.answer_cell(args))
        elif kind == "check":
            cells.append(cell.check_cell(args))
        elif kind == "tests":
            cells.append(cell.tests_cell(args))
        elif kind == "question":
            grade_id, points = args.split()
            cells.extend(cell.question_cells(grade_id, float(points), content, bonus=notebook in BONUS))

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
