"""Turn a submission (.py, .ipynb, or a folder of them) into the statements to load.

From a notebook the grader takes the answer cells' imports, definitions,
assignments and ``if``/``try`` blocks, and from every other code cell only
imports, helper functions, classes and numeric constants (``CONSTANT_NAMES``);
bare expressions and loops are left out. A ``.py`` file reads like an answer
cell; an answer still the released stub defines nothing ("not written yet").
For each function the first that has it wins: an answer cell (the last one;
the notebook wins over ``my-answers/``), then ``my-answers/NAME.py``, then a
definition in another cell. A fallback to ``my-answers/`` is reported
(``Source.fell_back``). Each ``Statement`` is loaded on its own, so a failure
costs only the functions it defines. Nothing here executes the code.
Design notes: docs/internals.md, section autograder/grader/submission.py.
"""
from __future__ import annotations

import ast
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

from kinlib.assignment import ALL_FUNCTION_NAMES
from kinlib.workbook import is_stub  # noqa: F401 - the released answer cell, one rule for both (used below and by nbgrader_checks)

ANSWERS_FOLDER = "my-answers"
SKIPPED_FOLDERS = ("__pycache__", ANSWERS_FOLDER)
FELL_BACK = "unreadable notebook, answers from my-answers/"   # what the CLI's table marks
MAX_CELL_CHARACTERS = 200_000   # larger cells are refused, not parsed (ast.parse of huge input)


class SubmissionError(ValueError):
    """The submission cannot be read at all (names the file)."""


@dataclass
class Statement:
    """One top-level statement of the submission, loaded on its own."""
    where: str                 # "03-forward-kinematics.ipynb, cell 3 (answer-forward_kinematics)"
    line: int                  # its first line within that cell or file
    code: str
    defines: list[str]         # names it binds at top level


@dataclass
class Source:
    """What the child loads: the statements, and what was found on the way."""
    statements: list[Statement] = field(default_factory=list)
    files: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    not_written: dict = field(default_factory=dict)   # function -> where its stub answer is
    origin: dict = field(default_factory=dict)        # function -> where its answer was taken from
    constants: set = field(default_factory=set)       # names of the constants kept so far
    unreadable: list = field(default_factory=list)    # notebooks of a folder that could not be read
    from_my_answers: list = field(default_factory=list)   # functions my-answers/ gave (the fallback)

    @property
    def fell_back(self) -> bool:
        """A notebook could not be read and my-answers/ stood in for some of its functions
        (the CLI's table and results.json say so: ``FELL_BACK``)."""
        return bool(self.unreadable and self.from_my_answers)

    @property
    def text(self) -> str:
        """The kept statements as one text, to read (the child loads them one by one)."""
        return "\n\n".join(s.code for s in self.statements) + "\n"

    def to_json(self) -> str:
        """The statements as the sandboxed child reads them."""
        return json.dumps([asdict(s) for s in self.statements])


# ---- reading one cell or file ------------------------------------------------

KEPT_IN_ANSWERS = (ast.Import, ast.ImportFrom, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef,
                   ast.Assign, ast.AnnAssign, ast.AugAssign, ast.If, ast.Try)
KEPT_ELSEWHERE = (ast.Import, ast.ImportFrom, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)


def _without_magics(code: str) -> str:
    """IPython magics and shell lines blanked (line numbers stay)."""
    return "\n".join("" if line.lstrip().startswith(("%", "!")) else line
                     for line in code.splitlines())


def _parse(code: str, where: str, warnings: list[str]):
    if len(code) > MAX_CELL_CHARACTERS:
        warnings.append(f"{where}: skipped, it is longer than {MAX_CELL_CHARACTERS} characters")
        return None
    try:
        return ast.parse(code)
    except SyntaxError as error:
        warnings.append(f"{where}: skipped, it has a syntax error: {error.msg} (line {error.lineno})")
    except (RecursionError, MemoryError, ValueError):   # nested too deeply; NUL bytes
        warnings.append(f"{where}: skipped, it cannot be parsed (nested too deeply or not text)")
    return None


def _bound_names(node) -> list[str]:
    """Names a top-level statement binds (not looking inside function bodies)."""
    names, pending = [], [node]
    while pending:
        current = pending.pop()
        if isinstance(current, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.append(current.name)
            continue
        if isinstance(current, (ast.Import, ast.ImportFrom)):
            names += [(a.asname or a.name).split(".")[0] for a in current.names]
        elif isinstance(current, ast.Name) and isinstance(current.ctx, ast.Store):
            names.append(current.id)
        pending.extend(ast.iter_child_nodes(current))
    return names


# What a constant of a student's own cell may be made of: numbers and strings,
# numpy and math (``DEG = np.pi / 180``, ``I3 = np.eye(3)``), a few builtins,
# and constants defined before it. Nothing that reads a rig or runs a demo.
CONSTANT_NAMES = {"np", "numpy", "math", "float", "int", "bool", "str", "tuple", "list", "dict",
                  "range", "abs", "min", "max", "round", "len", "sum", "pow", "True", "False", "None"}


def _is_constant_assignment(node, constants: set) -> bool:
    """``NAME = expression`` built only from ``CONSTANT_NAMES`` and earlier constants."""
    if not isinstance(node, ast.Assign) or not all(isinstance(t, ast.Name) for t in node.targets):
        return False
    if any(isinstance(n, (ast.Lambda, ast.NamedExpr, ast.Await, ast.Yield, ast.YieldFrom,
                          ast.ListComp, ast.SetComp, ast.DictComp, ast.GeneratorExp))
           for n in ast.walk(node.value)):
        return False
    names = {n.id for n in ast.walk(node.value) if isinstance(n, ast.Name)}
    return names <= CONSTANT_NAMES | constants


def _has_student_definition(tree) -> bool:
    def is_student(decorator):
        target = decorator.func if isinstance(decorator, ast.Call) else decorator
        return (isinstance(target, ast.Name) and target.id == "student") or \
               (isinstance(target, ast.Attribute) and target.attr == "student")
    return any(isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
               and any(is_student(d) for d in node.decorator_list) for node in tree.body)


def _take(code: str, where: str, answer: bool, source: Source, written: dict, scratch: list):
    """Append the statements of one cell or file that grading keeps (definitions of
    assignment functions outside answer cells go to ``scratch``, the last resort)."""
    code = _without_magics(code)
    tree = _parse(code, where, source.warnings)
    if tree is None:
        return
    answer = answer or _has_student_definition(tree)
    lines = code.splitlines()
    for node in tree.body:
        if is_stub(node):
            if node.name in ALL_FUNCTION_NAMES:
                source.not_written.setdefault(node.name, where)
            continue
        kept = isinstance(node, KEPT_IN_ANSWERS) if answer else \
            (isinstance(node, KEPT_ELSEWHERE) or _is_constant_assignment(node, source.constants))
        if not kept:
            continue
        first = node.decorator_list[0].lineno if getattr(node, "decorator_list", None) else node.lineno
        statement = Statement(where, first, "\n".join(lines[first - 1:node.end_lineno]),
                              _bound_names(node))
        if not answer and any(name in ALL_FUNCTION_NAMES for name in statement.defines):
            scratch.append(statement)
            continue
        source.statements.append(statement)
        if isinstance(node, ast.Assign):
            source.constants.update(statement.defines)
        for name in statement.defines:
            if name in ALL_FUNCTION_NAMES:
                written[name] = where


def _cell_text(cell) -> str | None:
    text = cell.get("source", "")
    if isinstance(text, list) and all(isinstance(part, str) for part in text):
        return "".join(text)
    return text if isinstance(text, str) else None


def _read_notebook(path: Path, label: str, source: Source, written: dict, scratch: list):
    try:
        notebook = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError, RecursionError, MemoryError) as error:
        raise SubmissionError(f"{label}: not a readable notebook ({type(error).__name__})") from None
    cells = notebook.get("cells") if isinstance(notebook, dict) else None
    if not isinstance(cells, list):
        raise SubmissionError(f"{label}: not a notebook (no list of cells)")
    for number, cell in enumerate(cells):
        if not isinstance(cell, dict) or cell.get("cell_type") != "code":
            continue
        metadata = cell.get("metadata")
        nbgrader = metadata.get("nbgrader") if isinstance(metadata, dict) else None
        nbgrader = nbgrader if isinstance(nbgrader, dict) else {}
        grade_id = nbgrader.get("grade_id")
        where = f"{label}, cell {number}" + (f" ({grade_id})" if isinstance(grade_id, str) else "")
        text = _cell_text(cell)
        if text is None:
            source.warnings.append(f"{where}: skipped, its source is not text")
            continue
        _take(text, where, nbgrader.get("solution") is True, source, written, scratch)


def _read_file(path: Path, label: str, source: Source, written: dict, scratch: list):
    if path.suffix == ".ipynb":
        _read_notebook(path, label, source, written, scratch)
        return
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise SubmissionError(f"{label}: cannot read ({type(error).__name__})") from None
    _take(text, label, True, source, written, scratch)


# ---- a whole submission ------------------------------------------------------

def _visible(path: Path, root: Path) -> bool:
    return not any(part.startswith(".") or part in SKIPPED_FOLDERS
                   for part in path.relative_to(root).parts[:-1]) and not path.name.startswith(".")


def _answers_fallback(root: Path, written: dict, source: Source):
    """Statements from my-answers/ for the functions the submission has not written."""
    folders = sorted(p for p in root.rglob(ANSWERS_FOLDER) if p.is_dir()
                     and not any(part.startswith(".") for part in p.relative_to(root).parts))
    fallback, found = Source(), {}
    for name in ALL_FUNCTION_NAMES:
        if name in written:
            continue
        for folder in folders:
            path = folder / f"{name}.py"
            if path.is_file():
                label = str(path.relative_to(root))
                try:
                    _read_file(path, label, fallback, found, [])
                except SubmissionError as error:
                    source.warnings.append(str(error))
                    continue
                if name in found:
                    source.origin[name] = label
                    source.from_my_answers.append(name)
                    source.not_written.pop(name, None)
                    break
    source.statements[:0] = fallback.statements   # before the notebooks: theirs win on a clash
    source.warnings += fallback.warnings


def read_submission(path) -> Source:
    """The statements to load from a .py file, a notebook, or a folder of them.

    In a folder every ``.py`` and ``.ipynb`` file is read, in subfolders too
    (hidden ones such as ``.ipynb_checkpoints`` and ``__pycache__`` left out),
    in path order; ``my-answers/`` is the fallback described above. A file
    of a folder that cannot be read is a warning; a single file that cannot
    be read, or a folder with nothing in it, raises SubmissionError.
    """
    path = Path(path)
    source, written, scratch = Source(), {}, []
    if path.is_dir():
        files = sorted(p for p in path.rglob("*") if p.suffix in (".py", ".ipynb")
                       and p.is_file() and _visible(p, path))
        for file in files:
            label = str(file.relative_to(path))
            source.files.append(str(file))
            try:
                _read_file(file, label, source, written, scratch)
            except SubmissionError as error:
                source.warnings.append(str(error))
                if file.suffix == ".ipynb":
                    source.unreadable.append(label)
        _answers_fallback(path, written, source)
        if source.fell_back:
            source.warnings.append(f"{FELL_BACK}: {', '.join(source.unreadable)} could not be read; "
                                   f"{', '.join(source.from_my_answers)} from {ANSWERS_FOLDER}/")
        if not files and not source.origin:
            raise SubmissionError(f"{path.name}: folder has no .py or .ipynb files")
    elif path.is_file():
        if path.suffix not in (".py", ".ipynb"):
            raise SubmissionError(f"{path.name}: expected a .py or .ipynb file")
        source.files.append(str(path))
        _read_file(path, path.name, source, written, scratch)
    else:
        raise SubmissionError(f"{path}: no such file or folder")
    for name, where in written.items():
        source.origin.setdefault(name, where)
    for statement in scratch:   # the last resort, for what nothing else defines
        if any(name not in source.origin for name in statement.defines if name in ALL_FUNCTION_NAMES):
            source.statements.append(statement)
            for name in statement.defines:
                written.setdefault(name, statement.where)
    for name, where in written.items():
        source.origin.setdefault(name, where)
        source.not_written.pop(name, None)
    return source
