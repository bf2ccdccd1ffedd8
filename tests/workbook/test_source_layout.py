"""The rules of the source layout (issue 28), read from the source, not by running it.

* every tracked ``.py`` file has at most ``MAX_LINES`` lines (a longer one
  has more than one job: split it by job);
* no import circle among the ``autograder`` modules, counting the imports at
  the top of a module and those inside functions; an import inside a function
  is allowed only where ``LAZY_IMPORTS`` gives its reason (never "a circle");
* ``kinlib`` never imports ``autograder``; ``autograder.grader`` never
  imports ``autograder.lab``.
"""
import ast
import functools
import subprocess
from pathlib import Path

from conftest import REPO

MAX_LINES = 600

# Tracked files over MAX_LINES that this layout's issue did not split, each with why.
TOO_LONG_FOR_NOW: dict[str, str] = {}

# (importing module, imported module): why it is imported inside a function. No
# circle among them: test_no_import_circle_among_autograder_modules counts these too.
FOUND_LOCAL = "not a circle; a local import as found (its module is outside issue 28's runner part)"
LAZY_IMPORTS = {
    ("autograder.distribute.course", "autograder.grader.budgets"):
        "only the nbgrader timeout measures budgets; no other course command loads the grading",
    ("autograder.distribute.course", "autograder.grader.cases"): "as budgets, for that timeout",
    ("autograder.distribute.gradescope.build", "autograder.grader.cases.common"):
        "the grading cases load only when the CLI's course rigs are asked for",
    ("autograder.distribute.nbgrader_course", "autograder.grader.nbgrader_test_cells"):
        "nbgrader_test_cells imports nbgrader, needed only where autograde is configured",
    ("autograder.grader.budget_cache", "autograder.grader.batch"):
        "read at call time: tests/grader/test_budget_cache.py changes batch.grader_version; " + FOUND_LOCAL,
    ("autograder.grader.cases.common", "autograder.reference.catmull_rom_interpolation"): FOUND_LOCAL,
    ("autograder.grader.cases.common", "autograder.reference.copy_skeleton_at"): FOUND_LOCAL,
    ("autograder.grader.cases.common", "kinlib.bone"): FOUND_LOCAL,
    ("autograder.grader.cases.common", "kinlib.random_skeleton"): FOUND_LOCAL,
    ("autograder.grader.cli", "autograder.grader.budgets"): FOUND_LOCAL,
    ("autograder.grader.cli", "autograder.grader.grade"): FOUND_LOCAL,
    ("autograder.grader.cli", "autograder.grader.submission"): FOUND_LOCAL,
    ("autograder.grader.cli", "kinlib.assignment"): FOUND_LOCAL,
    ("autograder.grader.sandbox.child", "kinlib.assignment"):
        "the child's stubs module, imported in the sandbox only to put the proxies in it",
    ("autograder.reference", "autograder.reference._served_jacobian"):
        "only while grading: served_while_grading hands it to the child",
    ("autograder.lab.lecture.ik_tab", "autograder.reference"): FOUND_LOCAL,
    ("autograder.lab.jacobians", "autograder.lab.symbolic_fk"): "symbolic_fk needs CasADi, optional",
    ("autograder.lab.lecture.lecture_app", "kinlib.views.browser_drag"): "the browser's widgets, only when drawn",
    ("autograder.lab.readme_gifs", "kinlib.views"): "matplotlib and the widgets, only for the GIFs",
}

# Import circles left (each edge a function-level import, listed above too), with why.
KNOWN_CIRCLES: dict[tuple[str, str], str] = {}   # (module, module): why the circle is left (none is)
LAZY_IMPORTS.update(KNOWN_CIRCLES)


def tracked_python_files() -> list[Path]:
    listed = subprocess.run(["git", "ls-files", "*.py"], cwd=REPO, capture_output=True,
                            text=True, check=True).stdout.split()
    return [REPO / name for name in listed if (REPO / name).exists()]


def module_name(path: Path) -> str:
    parts = list(path.relative_to(REPO).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def is_module(name: str) -> bool:
    path = REPO.joinpath(*name.split("."))
    return path.with_suffix(".py").exists() or (path / "__init__.py").exists()


def imports_of(path: Path) -> list[tuple[str, bool]]:
    """``(module, inside_a_function)`` for every ``autograder``/``kinlib`` module ``path``
    imports, relative imports resolved; ``from . import x`` counts x where it is a module."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    found = []

    def visit(node, in_function):
        for child in ast.iter_child_nodes(node):
            inside = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef))
            if isinstance(child, ast.Import):
                found.extend((alias.name, inside) for alias in child.names)
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    parts = package.split(".")
                    base = parts[:len(parts) - (child.level - 1)]
                    module = ".".join(base + ([child.module] if child.module else []))
                else:
                    module = child.module
                submodules = [f"{module}.{alias.name}" for alias in child.names
                              if is_module(f"{module}.{alias.name}")]
                found.extend((m, inside) for m in (submodules or [module]))
            visit(child, inside)

    visit(tree, False)
    return [(module, inside) for module, inside in found
            if module.split(".")[0] in ("autograder", "kinlib")]


@functools.lru_cache(maxsize=None)   # read once for the tests below
def autograder_imports() -> dict[str, list[tuple[str, bool]]]:
    return {module_name(path): imports_of(path)
            for path in sorted((REPO / "autograder").rglob("*.py"))}


def test_every_tracked_python_file_has_at_most_600_lines():
    too_long = {str(path.relative_to(REPO)): n for path in tracked_python_files()
                if (n := len(path.read_text(encoding="utf-8").splitlines())) > MAX_LINES}
    unexpected = {name: n for name, n in too_long.items() if name not in TOO_LONG_FOR_NOW}
    assert unexpected == {}, f"split these by job (at most {MAX_LINES} lines): {unexpected}"
    fixed = sorted(set(TOO_LONG_FOR_NOW) - set(too_long))
    assert fixed == [], f"no longer too long: take them out of TOO_LONG_FOR_NOW: {fixed}"


def test_imports_inside_functions_are_listed_with_their_reason():
    lazy = {(module, imported) for module, imports in autograder_imports().items()
            for imported, inside in imports if inside}
    unlisted = sorted(lazy - set(LAZY_IMPORTS))
    assert unlisted == [], ("imports inside a function: import at the top, or list the "
                            f"reason in LAZY_IMPORTS (never to dodge a circle): {unlisted}")
    stale = sorted(set(LAZY_IMPORTS) - lazy)
    assert stale == [], f"no longer imported inside a function: {stale}"


def find_circle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import circle of ``graph`` (``[a, b, ..., a]``), or None."""
    state = {}   # module -> "open" while on the path, "done" once all below it are

    def walk(module, path):
        state[module] = "open"
        for imported in sorted(graph.get(module, ())):
            if state.get(imported) == "open":
                return path[path.index(imported):] + [imported]
            if imported not in state and (circle := walk(imported, path + [imported])):
                return circle
        state[module] = "done"
        return None

    for module in sorted(graph):
        if module not in state and (circle := walk(module, [module])):
            return circle
    return None


def test_find_circle_finds_one():
    assert find_circle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_circle({"a": {"b", "c"}, "b": {"c"}, "c": set()}) is None


def test_no_import_circle_among_autograder_modules():
    graph = {module: {imported for imported, _ in imports
                      if imported != module and (module, imported) not in KNOWN_CIRCLES}
             for module, imports in autograder_imports().items()}
    assert find_circle(graph) is None, f"an import circle: {' -> '.join(find_circle(graph))}"


def test_kinlib_never_imports_autograder():
    found = sorted({(module_name(path), imported) for path in (REPO / "kinlib").rglob("*.py")
                    for imported, _ in imports_of(path) if imported.startswith("autograder")})
    assert found == []


def test_the_grader_never_imports_the_lab():
    found = sorted({(module, imported) for module, imports in autograder_imports().items()
                    if module.startswith("autograder.grader")
                    for imported, _ in imports if imported.startswith("autograder.lab")})
    assert found == []
