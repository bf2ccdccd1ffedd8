"""The README's tables of the assignment functions, written from ``functions.FUNCTIONS``.

``make readme-tables`` (``python -m kinlib.assignment.readme_tables``)
rewrites what stands between each pair of markers in README.md;
``python -m kinlib.assignment.readme_tables --check`` exits 1 where they
are stale (``tests/kinlib/test_assignment_functions.py`` checks the same).
"""
from __future__ import annotations

import importlib
import inspect
import sys
from pathlib import Path

from .functions import AssignmentFunction, assignment_functions

README = Path(__file__).resolve().parents[2] / "README.md"
TABLE_MARKERS = {
    "functions-table": ("<!-- functions-table:start -->", "<!-- functions-table:end -->"),
}


def _call(function: AssignmentFunction) -> str:
    """``name(arguments)`` as the stub declares them."""
    stub = getattr(importlib.import_module(f"kinlib.assignment.{function.name}"), function.name)
    return f"{function.name}({', '.join(inspect.signature(stub).parameters)})"


def functions_table() -> str:
    """The README's table of the assignment's functions (no bonus): call, what it returns, points."""
    rows = ["| function | returns | points |", "|---|---|---|"]
    rows += [f"| `{_call(f)}` | {f.returns} | {f.points} |" for f in assignment_functions()]
    return "\n".join(rows)


TABLES = {"functions-table": functions_table}


def with_tables(text: str, source: str = "README.md") -> str:
    """``text`` with every table between its markers written anew from ``FUNCTIONS``.

    Raises
    ------
    ValueError
        If a pair of markers is missing from ``source`` or comes in the wrong order.
    """
    for key, (start, end) in TABLE_MARKERS.items():
        begin, finish = text.find(start), text.find(end)
        if begin < 0 or finish < begin:
            raise ValueError(f"{source}: the markers {start} ... {end} are missing or out of order")
        text = text[:begin + len(start)] + "\n" + TABLES[key]() + "\n" + text[finish:]
    return text


def main(argv: list[str]) -> int:
    """Rewrite the README's tables; with ``--check`` only exit 1 if they are stale."""
    if argv not in ([], ["--check"]):
        print("usage: python -m kinlib.assignment.readme_tables [--check]", file=sys.stderr)
        return 2
    text = README.read_text(encoding="utf-8")
    new = with_tables(text, str(README))
    if argv == ["--check"]:
        if new != text:
            print(f"{README}: the function tables are stale: run make readme-tables", file=sys.stderr)
            return 1
        return 0
    if new != text:
        README.write_text(new, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
