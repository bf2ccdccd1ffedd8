"""How the workbook's notebooks share the functions a student writes.

A student writes each assignment function in a notebook cell under ``@student``::

    from kinlib.workbook import student

    @student
    def euler_angles_to_transform(xzx):
        ...

From then on every view and later step asks ``solution(name)`` for it, so the
student's own version runs everywhere. ``@student`` also saves its source in the
answers folder (``my-answers/`` beside the notebooks, or ``$KINLIB_ANSWERS``), and
``load_answers(globals())`` in a later notebook brings it back. Until a function is
written (an answer cell still as released writes nothing, ``is_blank``),
``solution(name)`` is the stub, whose NotImplementedError says which notebook to
visit. A cell that calls a student's function starts with ``if ready(NAME):``, which
prints where to write it, so "Run All" goes on. Lecturers and TAs plug in the
reference with ``use(autograder.reference)``.
"""
from __future__ import annotations

import ast
import inspect
import os
import textwrap
from pathlib import Path

from . import assignment
from .assignment import ALL_FUNCTION_NAMES   # the assignment's and the bonus ones (assignment/functions.py)

_solutions: dict = {}


def answers_folder() -> Path:
    """Where ``@student`` saves sources: ``$KINLIB_ANSWERS`` or ``./my-answers``."""
    return Path(os.environ.get("KINLIB_ANSWERS", Path.cwd() / "my-answers"))


def student(function):
    """Register ``function`` as the student's version of the assignment
    function of the same name, and save its source for later notebooks.

    What the function uses from the notebook goes into the saved file too:
    helper functions defined in the notebook, imported modules and simple
    constants, so it works again when ``load_answers`` brings it back.

    An answer cell still as released (``is_blank``) registers and saves
    nothing, and takes back a version registered before (a saved one that
    ``load_answers`` brought): the notebook is the answer, and it is blank.
    The function itself is returned unchanged either way.
    """
    name = function.__name__
    if name not in ALL_FUNCTION_NAMES:
        raise ValueError(f"@student: {name!r} is not one of the assignment functions "
                         f"({', '.join(ALL_FUNCTION_NAMES)})")
    if is_blank(function):
        _solutions.pop(name, None)
        return function
    _solutions[name] = function
    try:
        source = _source_with_helpers(function)
    except (OSError, TypeError):  # defined where no source is kept (e.g. exec)
        return function
    try:
        folder = answers_folder()
        folder.mkdir(parents=True, exist_ok=True)
        (folder / f"{name}.py").write_text(source, encoding="utf-8")
    except OSError:
        pass  # a read-only place (e.g. the grader's sandbox): nothing to share with
    return function


def is_stub(node) -> bool:
    """A ``def`` whose body (after its docstring) only raises NotImplementedError:
    an answer cell as released (the grader's ``submission`` module uses this one too)."""
    if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
        return False
    body = node.body[1:] if ast.get_docstring(node) is not None else node.body
    body = [statement for statement in body if not isinstance(statement, ast.Pass)]
    if len(body) != 1 or not isinstance(body[0], ast.Raise) or body[0].exc is None:
        return False
    raised = body[0].exc.func if isinstance(body[0].exc, ast.Call) else body[0].exc
    return isinstance(raised, ast.Name) and raised.id == "NotImplementedError"


def is_blank(function) -> bool:
    """True if ``function`` is an answer cell as released: its body only
    ``raise NotImplementedError()`` (after the docstring).

    False where its source cannot be read (then it counts as written).
    """
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(function)))
    except (OSError, TypeError, SyntaxError):
        return False
    return bool(tree.body) and is_stub(tree.body[0])


def _names_used(code) -> set:
    names = set(code.co_names)
    for constant in code.co_consts:
        if inspect.iscode(constant):
            names |= _names_used(constant)
    return names


def _own_source(function) -> str:
    lines = textwrap.dedent(inspect.getsource(function)).splitlines()
    while lines and lines[0].lstrip().startswith("@"):   # drop @student itself
        lines.pop(0)
    return "\n".join(lines) + "\n"


def _source_with_helpers(function) -> str:
    """The function's source, preceded by what it needs from its notebook."""
    header, helpers, seen = [], [], {function.__name__}
    pending = [function]
    while pending:
        current = pending.pop()
        for used in sorted(_names_used(current.__code__)):
            if used in seen or used in ALL_FUNCTION_NAMES or used not in current.__globals__:
                continue
            seen.add(used)
            value = current.__globals__[used]
            if inspect.ismodule(value):
                header.append(f"import {value.__name__} as {used}" if value.__name__ != used
                              else f"import {used}")
            elif inspect.isfunction(value) and value.__module__ == current.__module__:
                try:
                    helpers.append(_own_source(value))
                    pending.append(value)
                except (OSError, TypeError):  # no source kept for it: cannot carry it along
                    pass
            elif inspect.isfunction(value) or inspect.isclass(value):
                header.append(f"from {value.__module__} import {value.__name__} as {used}")
            elif isinstance(value, (bool, int, float, str, tuple)) and len(repr(value)) < 200:
                header.append(f"{used} = {value!r}")
    parts = ["\n".join(header) + "\n"] if header else []
    return "\n\n".join(parts + helpers[::-1] + [_own_source(function)])


def use(functions):
    """Plug in a whole set of functions, e.g. ``use(autograder.reference)``.

    ``functions`` is a module or a dict; every assignment name it has is used.
    """
    for name in ALL_FUNCTION_NAMES:
        value = functions.get(name) if isinstance(functions, dict) else getattr(functions, name, None)
        if callable(value):
            _solutions[name] = value


def forget(name: str | None = None):
    """Go back to the stub for ``name`` (or for every function)."""
    if name is None:
        _solutions.clear()
    else:
        _solutions.pop(name, None)


def solution(name: str):
    """The function that runs for ``name``: the student's (or the plugged-in
    reference), else the stub that says which notebook implements it."""
    if name not in ALL_FUNCTION_NAMES:
        raise ValueError(f"solution: {name!r} is not one of {', '.join(ALL_FUNCTION_NAMES)}")
    return _solutions.get(name) or getattr(assignment, name)


def written(name: str) -> bool:
    """Has a version of ``name`` been written or plugged in?"""
    return name in _solutions


# Preamble for loaded answers: what the workbook's answer cells may use.
_PREAMBLE = "import math\nimport numpy as np\nimport kinlib\nfrom kinlib import Bone\n"


def load_answers(namespace: dict | None = None, folder=None) -> list[str]:
    """Bring back the functions saved by ``@student`` in earlier notebooks.

    Each saved source runs in a fresh module whose other assignment names
    resolve through ``solution`` at call time; the functions are registered
    and, when ``namespace`` is given (pass ``globals()``), put into it.
    Returns the names loaded. A saved file that fails to load is reported
    and skipped, so one broken answer does not stop the others; one whose
    function is still blank (saved by an older kinlib) is skipped silently.
    """
    folder = Path(folder) if folder is not None else answers_folder()
    loaded = []
    for name in ALL_FUNCTION_NAMES:
        path = folder / f"{name}.py"
        if not path.is_file() or name in _solutions or _saved_blank(path, name):
            continue
        module = {"__name__": f"answers.{name}"}
        exec(_PREAMBLE, module)
        for other in ALL_FUNCTION_NAMES:
            if other != name:
                module[other] = _late(other)
        try:
            exec(compile(path.read_text(encoding="utf-8"), str(path), "exec"), module)
            _solutions[name] = module[name]
            loaded.append(name)
        except Exception as error:  # noqa: BLE001 - tell the student, keep going
            print(f"could not load your {name} from {path}: {type(error).__name__}: {error}")
    if namespace is not None:
        namespace.update({name: _solutions[name] for name in ALL_FUNCTION_NAMES if name in _solutions})
    return loaded


def _saved_blank(path: Path, name: str) -> bool:
    """True if the saved file's definition of ``name`` is still the released blank."""
    try:
        tree = ast.parse(path.read_text(encoding="utf-8"))
    except (OSError, SyntaxError, ValueError):
        return False   # load_answers reports it
    return any(is_stub(node) for node in tree.body
               if isinstance(node, ast.FunctionDef) and node.name == name)


def ready(*names: str) -> bool:
    """True if every function named is written; else one line per missing one, and False.

    For a notebook cell that calls the student's functions itself::

        if ready("euler_angles_to_transform"):
            R = euler_angles_to_transform([0, 90, 0])

    The line says which notebook to fill the function in, so a cell run
    before its functions are written says why it did nothing, and "Run All"
    goes on. While nbgrader autogrades (``autograding``) it is False too, with
    one line saying why: only the hidden test cells run the student's code then.

    Raises
    ------
    ValueError
        If a name is not one of the assignment functions.
    """
    if autograding():
        print(f"this cell is {AUTOGRADING_MESSAGE}")
        return False
    from .assignment.functions import BY_NAME

    not_yet = missing(*names)
    for name in not_yet:
        notebook = BY_NAME[name].notebook
        print(f"this cell needs {name}, which is not written yet: fill it in in notebooks/{notebook}, "
              "then run this cell again")
    return not not_yet


def missing(*names: str) -> list[str]:
    """Those of ``names`` that are not written yet (all of them while nbgrader
    autograding runs, as for ``ready``), in the order given, each once.

    Raises
    ------
    ValueError
        If a name is not one of the assignment functions.
    """
    for name in names:
        if name not in ALL_FUNCTION_NAMES:
            raise ValueError(f"{name!r} is not one of the assignment functions "
                             f"({', '.join(ALL_FUNCTION_NAMES)})")
    return [name for name in dict.fromkeys(names) if autograding() or not written(name)]


def _late(name):
    def call(*args, **kwargs):
        return solution(name)(*args, **kwargs)
    call.__name__ = name
    return call


def not_written_message(name: str) -> str:
    from .assignment._not_written import message
    return message(name)


AUTOGRADING_MESSAGE = ("not run while nbgrader autogrades: the hidden test cells grade "
                       "each function within its CPU budget, and a slow demo must not "
                       "time out the whole notebook")


def autograding() -> bool:
    """True while nbgrader autogrades the notebook (it sets NBGRADER_EXECUTION).

    Then the workbook's demos and visible checks do not call the student's
    functions: only the hidden test cells do, each under the grader's CPU
    budget, so no demo can time out the notebook and lose the student's grade.
    """
    return os.environ.get("NBGRADER_EXECUTION") == "autograde"


def try_call(name: str, *args):
    """``(value, None)``, or ``(None, message)`` when the function is not
    written yet or fails, or while nbgrader autogrades (``autograding``):
    for widgets, which show the message and go on."""
    if autograding():
        return None, f"{name}: {AUTOGRADING_MESSAGE}"
    try:
        return solution(name)(*args), None
    except NotImplementedError as error:
        # A released answer cell raises a bare NotImplementedError: say where to go.
        return None, str(error) or not_written_message(name)
    except Exception as error:  # noqa: BLE001 - a student's bug must not kill the widget
        return None, f"{name} raised {type(error).__name__}: {error}"
