"""Turn a submission (.py, .ipynb, or a folder of them) into one Python source.

From notebooks, answer cells (nbgrader ``solution`` cells) are kept whole;
from every other code cell only definitions are kept: imports, functions,
classes and assignments that call nothing, so that widgets, plots and demo
cells do not run while grading. Nothing here executes the submission's code.
"""
from __future__ import annotations

import ast
import json
from dataclasses import dataclass, field
from pathlib import Path


class SubmissionError(ValueError):
    """The submission cannot be read at all (names the file)."""


@dataclass
class Source:
    text: str
    files: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)


DEFINITIONS = (ast.Import, ast.ImportFrom, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)


def _calls_nothing(node) -> bool:
    return not any(isinstance(n, (ast.Call, ast.Await, ast.Yield)) for n in ast.walk(node.value))


def _definitions(code: str, where: str, warnings: list[str]) -> str:
    """The top-level definitions of a notebook cell, as source text."""
    lines = [line for line in code.splitlines()
             if not line.lstrip().startswith(("%", "!"))]   # IPython magics and shell lines
    code = "\n".join(lines)
    try:
        tree = ast.parse(code)
    except SyntaxError as error:
        warnings.append(f"{where}: skipped, it has a syntax error: {error.msg} (line {error.lineno})")
        return ""
    lines, text = code.splitlines(), []
    for node in tree.body:
        if isinstance(node, DEFINITIONS) or (isinstance(node, (ast.Assign, ast.AnnAssign))
                                             and node.value is not None and _calls_nothing(node)):
            decorators = getattr(node, "decorator_list", None)
            first = decorators[0].lineno if decorators else node.lineno
            text.append("\n".join(lines[first - 1:node.end_lineno]))
    return "\n\n".join(text)


def _answer_cell(code: str, where: str, warnings: list[str]) -> str:
    """An answer cell, whole (magics dropped), if it parses."""
    code = "\n".join(line for line in code.splitlines()
                     if not line.lstrip().startswith(("%", "!")))
    try:
        ast.parse(code)
    except SyntaxError as error:
        warnings.append(f"{where}: skipped, it has a syntax error: {error.msg} (line {error.lineno})")
        return ""
    return code


def _notebook(path: Path, warnings: list[str]) -> str:
    try:
        notebook = json.loads(path.read_text(encoding="utf-8"))
        cells = notebook["cells"]
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError) as error:
        raise SubmissionError(f"{path.name}: not a readable notebook ({error})") from None
    parts = []
    for number, cell in enumerate(cells):
        if not isinstance(cell, dict) or cell.get("cell_type") != "code":
            continue
        source = cell.get("source", "")
        source = "".join(source) if isinstance(source, list) else str(source)
        where = f"{path.name}: cell {number}"
        metadata = cell.get("metadata", {})
        is_answer = isinstance(metadata, dict) and isinstance(metadata.get("nbgrader"), dict) \
            and metadata["nbgrader"].get("solution") is True
        part = _answer_cell(source, where, warnings) if is_answer else _definitions(source, where, warnings)
        if part:
            parts.append(f"# --- {path.name}, cell {number}\n{part}")
    return "\n\n".join(parts)


def read_submission(path) -> Source:
    """One Python source from a .py file, a notebook, or a folder of them."""
    path = Path(path)
    if path.is_dir():
        files = sorted(p for p in path.iterdir()
                       if p.suffix in (".py", ".ipynb") and not p.name.startswith("."))
        if not files:
            raise SubmissionError(f"{path.name}: folder has no .py or .ipynb files")
    elif path.is_file():
        files = [path]
    else:
        raise SubmissionError(f"{path}: no such file or folder")
    source = Source("", [str(f) for f in files])
    parts = []
    for file in files:
        if file.suffix == ".ipynb":
            parts.append(_notebook(file, source.warnings))
        elif file.suffix == ".py":
            try:
                parts.append(file.read_text(encoding="utf-8"))
            except (OSError, UnicodeDecodeError) as error:
                raise SubmissionError(f"{file.name}: cannot read ({error})") from None
        else:
            raise SubmissionError(f"{file.name}: expected a .py or .ipynb file")
    source.text = "\n\n".join(parts) + "\n"
    return source
