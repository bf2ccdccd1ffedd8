"""The import rules between the packages (issue 28), read from the source, not by running it.

* ``autograder.grader`` (marking) imports neither ``autograder.distribute``
  (making and shipping a course) nor ``autograder.lab`` (the lecturer's);
* ``autograder.distribute`` may import the grader, never ``autograder.lab``;
* ``kinlib`` (what students get) imports no ``autograder`` at all.

Every ``import`` and ``from ... import`` counts, at the top of a module or
inside a function (a lazy import is still an import), relative ones
resolved. The one exception is the shim that keeps the old command
``python -m autograder.grader.gradescope.build`` working (``SHIMS``).
"""
import ast
from pathlib import Path

import pytest

from conftest import REPO

SHIMS = {"autograder.grader.gradescope.build"}   # runs autograder.distribute's build; imported by nothing


def _module_name(path: Path, root: Path = REPO) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(path: Path, root: Path = REPO) -> set[str]:
    """Every module ``path`` (under ``root``) imports, relative imports made absolute."""
    name = _module_name(path, root)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module
            found.add(module)
            found.update(f"{module}.{alias.name}" for alias in node.names)   # from autograder import lab
    return found


def _breaches(package: str, forbidden: tuple[str, ...], root: Path = REPO) -> list[str]:
    folder = root.joinpath(*package.split("."))
    breaches = []
    for path in sorted(folder.rglob("*.py")):
        if _module_name(path, root) in SHIMS:
            continue
        for module in sorted(imported_modules(path, root)):
            if any(module == f or module.startswith(f + ".") for f in forbidden):
                breaches.append(f"{path.relative_to(root)} imports {module}")
    return breaches


@pytest.mark.parametrize("package, forbidden", [
    ("autograder.grader", ("autograder.distribute", "autograder.lab")),
    ("autograder.distribute", ("autograder.lab",)),
    ("kinlib", ("autograder",)),
])
def test_a_package_imports_nothing_its_rule_forbids(package, forbidden):
    assert REPO.joinpath(*package.split(".")).is_dir()
    assert _breaches(package, forbidden) == []


def test_the_check_sees_relative_lazy_and_from_package_imports(tmp_path):
    """The check itself, on a copy of the layout: each way of writing a forbidden import is found."""
    grader = tmp_path / "autograder" / "grader"
    grader.mkdir(parents=True)
    (grader / "probe.py").write_text("def later():\n    from ..distribute import course\n"
                                     "from .. import lab\nimport autograder.distribute.release\n"
                                     "from . import runner\n", encoding="utf-8")
    found = _breaches("autograder.grader", ("autograder.distribute", "autograder.lab"), root=tmp_path)
    assert sorted(found) == sorted(
        f"autograder/grader/probe.py imports {m}" for m in
        ["autograder.distribute", "autograder.distribute.course", "autograder.lab",
         "autograder.distribute.release"])
