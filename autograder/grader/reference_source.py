"""The reference solutions as source text: the one reader of ``autograder/reference/NAME.py``.

* ``reference_body(name)`` — the body of the reference function, with its
  module's helpers nested in it: what the workbook's answer cells hold
  between nbgrader's solution markers (``autograder.distribute.workbook_cells``);
* ``solution_source(name)`` — the reference as a student's ``.py`` file would
  have it: what the grader grades as the reference's own submission when it
  measures the CPU budgets (``budgets.reference_program``), and what tests
  write as a correct answer.

It lives in the grader, not beside the cells that use it, because the
budgets need it and the grader never imports ``autograder.distribute``.
"""
from __future__ import annotations

import ast
import re
import textwrap
from pathlib import Path

from kinlib.assignment import ALL_FUNCTION_NAMES

REFERENCE_DIR = Path(__file__).resolve().parents[1] / "reference"


def _known(name: str, who: str):
    if name not in ALL_FUNCTION_NAMES:
        raise ValueError(f"{who}: unknown assignment function {name!r}")


def reference_body(name: str) -> str:
    """The body of the reference function, with its module's helpers nested in it."""
    _known(name, "reference_body")
    source = (REFERENCE_DIR / f"{name}.py").read_text()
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


_DROPPED = re.compile(r"^(from \.\S* import .*|from kinlib\.assignment import \w+ as _stub"
                      r"|@specified_by\(.*\))$")


def solution_source(name: str) -> str:
    """The reference of ``name`` as a student's ``.py`` file would have it.

    ``autograder/reference/<name>.py`` without its relative imports, the stub
    import and the ``@specified_by`` decorator: the other assignment functions
    are then called by their global names.
    """
    _known(name, "solution_source")
    text = (REFERENCE_DIR / f"{name}.py").read_text(encoding="utf-8")
    kept = [line for line in text.splitlines() if not _DROPPED.match(line)]
    return re.sub(r"\n{3,}", "\n\n\n", "\n".join(kept)).strip() + "\n"
