"""Build test submissions from the corpus in this folder.

A submission is the text of ``base_solution.py`` (a correct solution of the
ten assignment functions), optionally followed by a *snippet*: a small file
whose first line is a docstring ``\"\"\"target: <function_name>. <description>\"\"\"``
and which redefines that one function (the later ``def`` wins).

* ``mutants/*.py``: snippets with a bug; each must differ from the spec.
* ``alternatives/*.py``: snippets that are correct in another way; each must
  agree with the reference.

Only the standard library is used here, so a grader can import this file
without importing the submissions.
"""
from __future__ import annotations

import ast
import re
from pathlib import Path

HERE = Path(__file__).resolve().parent
BASE = HERE / "base_solution.py"
KINDS = ("mutants", "alternatives")
FUNCTION_NAMES = (
    "euler_angles_to_transform", "forward_kinematics", "transformed_tips",
    "catmull_rom_interpolation", "linear_blend_skinning", "copy_skeleton_at",
    "end_effectors_objective_and_gradient", "kinematics_jacobian",
    "line_search", "projected_gradient_descent",
)
_DOCSTRING = re.compile(r"\Atarget:\s*(?P<target>\w+)\.\s+(?P<description>\S.*)\Z", re.S)


def submission_text(snippet_path: str | Path | None = None) -> str:
    """The base solution's text, followed by ``"\\n\\n"`` and the snippet's if one is given."""
    base = BASE.read_text(encoding="utf-8")
    if snippet_path is None:
        return base
    return base + "\n\n" + Path(snippet_path).read_text(encoding="utf-8")


def snippets(kind: str) -> list[Path]:
    """The snippet files of ``kind`` ("mutants" or "alternatives"), sorted by name."""
    if kind not in KINDS:
        raise ValueError(f"snippets: kind must be one of {KINDS}, got {kind!r}")
    return sorted((HERE / kind).glob("*.py"))


def _parse(snippet_path: str | Path) -> re.Match:
    path = Path(snippet_path)
    text = path.read_text(encoding="utf-8")
    if not text.startswith('"""'):
        raise ValueError(f"{path}: line 1 must open the docstring "
                         '"""target: <function_name>. <description>"""')
    docstring = ast.get_docstring(ast.parse(text, filename=str(path)), clean=False)
    match = _DOCSTRING.match((docstring or "").strip())
    if match is None:
        raise ValueError(f"{path}: docstring must read 'target: <function_name>. "
                         f"<description>', got {docstring!r}")
    if match["target"] not in FUNCTION_NAMES:
        raise ValueError(f"{path}: target {match['target']!r} is not one of the "
                         f"ten functions {FUNCTION_NAMES}")
    return match


def validate(snippet_path: str | Path) -> str:
    """Check a snippet's format and return its target.

    Line 1 opens the docstring ``target: <function_name>. <description>``;
    after it come only imports and exactly one top-level ``def``, of the
    target. Raises ValueError otherwise.
    """
    path = Path(snippet_path)
    name = target(path)
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    defs = []
    for node in tree.body[1:]:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            continue
        if isinstance(node, ast.FunctionDef):
            defs.append(node.name)
            continue
        raise ValueError(f"{path}:{node.lineno}: only imports and one def may follow "
                         f"the docstring, found {type(node).__name__}")
    if defs != [name]:
        raise ValueError(f"{path}: must define exactly one function, {name}; defines {defs}")
    return name


def target(snippet_path: str | Path) -> str:
    """The function a snippet redefines, from its docstring."""
    return _parse(snippet_path)["target"]


def description(snippet_path: str | Path) -> str:
    """The rest of the docstring: what the bug (or the difference) is."""
    return " ".join(_parse(snippet_path)["description"].split())
