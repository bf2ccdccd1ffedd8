"""Build test submissions from the corpus in this folder.

Every submission starts from ``base_solution.py`` (a correct solution of the
assignment functions). Each corpus file opens with ``\"\"\"target: <function_name>.
<description>\"\"\"`` and is either

* a *patch* (``mutants/``): ``FIND = \"\"\"...\"\"\"`` and ``REPLACE = \"\"\"...\"\"\"``
  (or ``PATCHES = [(find, replace), ...]``), string literals only; each
  ``find`` must occur exactly once; mutants must differ from the spec; or
* a *snippet* (``alternatives/``): imports and one ``def`` of the target,
  appended to the base (the later ``def`` wins); alternatives agree with the
  reference.

Only the standard library and kinlib's list of the functions are used here, so a
grader can import this file without importing the submissions.
Design notes: docs/internals.md, section tests/submissions/build.py.
"""
from __future__ import annotations

import ast
import re
from pathlib import Path

from kinlib.assignment import FUNCTION_NAMES   # kinlib/assignment/functions.py

HERE = Path(__file__).resolve().parent
BASE = HERE / "base_solution.py"
KINDS = ("mutants", "alternatives")
PATCH_NAMES = ("FIND", "REPLACE", "PATCHES")
_DOCSTRING = re.compile(r"\Atarget:\s*(?P<target>\w+)\.\s+(?P<description>\S.*)\Z", re.S)


def submission_text(snippet_path: str | Path | None = None) -> str:
    """The text of a submission: the base solution, patched or followed by a snippet.

    Without ``snippet_path``, the base solution's text. For a patch (a file
    assigning FIND/REPLACE or PATCHES), the base text with the replacements
    made; for a snippet, the base text followed by ``"\\n\\n"`` and the
    snippet's. Raises ValueError if a patch's FIND does not occur exactly once.
    """
    base = BASE.read_text(encoding="utf-8")
    if snippet_path is None:
        return base
    path = Path(snippet_path)
    text = path.read_text(encoding="utf-8")
    pairs = _patches(path, ast.parse(text, filename=str(path)))
    if pairs is None:
        return base + "\n\n" + text
    return _apply(path, base, pairs)


def is_patch(snippet_path: str | Path) -> bool:
    """Whether the file is a patch (FIND/REPLACE or PATCHES) rather than a snippet."""
    path = Path(snippet_path)
    return _patches(path, ast.parse(path.read_text(encoding="utf-8"), filename=str(path))) is not None


def snippets(kind: str) -> list[Path]:
    """The files of ``kind`` ("mutants" or "alternatives"), sorted by name."""
    if kind not in KINDS:
        raise ValueError(f"snippets: kind must be one of {KINDS}, got {kind!r}")
    return sorted((HERE / kind).glob("*.py"))


def _assigned_name(node: ast.stmt) -> str | None:
    if (isinstance(node, ast.Assign) and len(node.targets) == 1
            and isinstance(node.targets[0], ast.Name)):
        return node.targets[0].id
    return None


def _patches(path: Path, tree: ast.Module) -> list[tuple[str, str]] | None:
    """The (find, replace) pairs of a patch file, None if the file assigns none of PATCH_NAMES."""
    values = {}
    for node in tree.body:
        name = _assigned_name(node)
        if name in PATCH_NAMES:
            if name in values:
                raise ValueError(f"{path}:{node.lineno}: {name} is assigned twice")
            try:
                values[name] = ast.literal_eval(node.value)
            except ValueError:
                raise ValueError(f"{path}:{node.lineno}: {name} must be a literal "
                                 "(strings, or a list of (find, replace) pairs of strings)") from None
    if not values:
        return None
    if "PATCHES" in values:
        if "FIND" in values or "REPLACE" in values:
            raise ValueError(f"{path}: give either FIND and REPLACE or PATCHES, not both")
        pairs = values["PATCHES"]
        if not (isinstance(pairs, (list, tuple)) and pairs
                and all(isinstance(p, (list, tuple)) and len(p) == 2 for p in pairs)):
            raise ValueError(f"{path}: PATCHES must be a non-empty list of (find, replace) pairs")
        pairs = [tuple(p) for p in pairs]
    else:
        missing = [name for name in ("FIND", "REPLACE") if name not in values]
        if missing:
            raise ValueError(f"{path}: a patch needs both FIND and REPLACE; {missing[0]} is missing")
        pairs = [(values["FIND"], values["REPLACE"])]
    for k, (find, replace) in enumerate(pairs):
        if not (isinstance(find, str) and isinstance(replace, str)):
            raise ValueError(f"{path}: patch {k}: FIND and REPLACE must be strings")
        if not find:
            raise ValueError(f"{path}: patch {k}: FIND is empty")
        if find == replace:
            raise ValueError(f"{path}: patch {k}: REPLACE is the same as FIND")
    return pairs


def _apply(path: Path, base: str, pairs: list[tuple[str, str]]) -> str:
    text = base
    for k, (find, replace) in enumerate(pairs):
        label = "FIND" if len(pairs) == 1 else f"PATCHES[{k}] find"
        for where, haystack in (("base_solution.py", base), ("the text patched so far", text)):
            count = haystack.count(find)
            if count != 1:
                raise ValueError(f"mutant {path.name}: {label} must occur exactly once in "
                                 f"{where}, occurs {count} times: {_excerpt(find)}")
        text = text.replace(find, replace, 1)
    return text


def _excerpt(text: str) -> str:
    first = text.strip().splitlines()[0] if text.strip() else text
    return repr(first if len(first) <= 70 else first[:67] + "...")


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
                         f"assignment functions {FUNCTION_NAMES}")
    return match


def validate(snippet_path: str | Path) -> str:
    """Check a file's format and return its target.

    Line 1 opens the docstring ``target: <function_name>. <description>``.
    A patch (required in ``mutants/``) has after it only ``FIND = ...`` and
    ``REPLACE = ...``, or ``PATCHES = [...]``, all string literals; its FIND
    strings occur exactly once in the base, and the patched text differs from
    the base and still parses. A snippet (required in ``alternatives/``) has
    after it only imports and exactly one top-level ``def``, of the target.
    Raises ValueError otherwise.
    """
    path = Path(snippet_path)
    name = target(path)
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    patch = _patches(path, tree) is not None
    folder = path.resolve().parent
    if folder == HERE / "mutants" and not patch:
        raise ValueError(f"{path}: a mutant must be a patch of base_solution.py "
                         "(FIND = ..., REPLACE = ... or PATCHES = [...]), not a function")
    if folder == HERE / "alternatives" and patch:
        raise ValueError(f"{path}: an alternative must be a snippet (imports and one def), "
                         "not a patch")
    if patch:
        _validate_patch(path, tree, name)
    else:
        _validate_snippet(path, tree, name)
    return name


def _validate_patch(path: Path, tree: ast.Module, name: str) -> None:
    for node in tree.body[1:]:
        assigned = _assigned_name(node)
        if assigned not in PATCH_NAMES:
            raise ValueError(f"{path}:{node.lineno}: only FIND = ..., REPLACE = ... or "
                             f"PATCHES = [...] may follow the docstring, found "
                             f"{ast.unparse(node).splitlines()[0][:60]!r}")
        if not all(isinstance(n, ast.Constant) and isinstance(n.value, str)
                   for n in ast.walk(node.value) if isinstance(n, ast.Constant)):
            raise ValueError(f"{path}:{node.lineno}: {assigned} must hold string literals only")
    base = BASE.read_text(encoding="utf-8")
    text = submission_text(path)  # checks that every FIND occurs exactly once
    if text == base:
        raise ValueError(f"{path}: the patched text is the same as base_solution.py")
    try:
        patched = ast.parse(text, filename=f"{path.name} applied to base_solution.py")
    except SyntaxError as error:
        raise ValueError(f"{path}: the patched base_solution.py does not parse: "
                         f"line {error.lineno}: {error.msg}") from None
    changed = _changed_parts(ast.parse(base), patched)
    if not changed <= {name, "imports"}:
        raise ValueError(f"{path}: a patch may change its target {name} (and the imports) "
                         f"only; it changes {sorted(changed)}")


def _changed_parts(before: ast.Module, after: ast.Module) -> set[str]:
    """Names of the top-level functions that differ, plus "imports" and "other" for the rest."""
    def parts(tree):
        functions, imports, other = {}, [], []
        for node in tree.body:
            if isinstance(node, ast.FunctionDef):
                functions[node.name] = ast.dump(node)
            elif isinstance(node, (ast.Import, ast.ImportFrom)):
                imports.append(ast.dump(node))
            else:
                other.append(ast.dump(node))
        return functions, imports, other

    (f0, i0, o0), (f1, i1, o1) = parts(before), parts(after)
    changed = {n for n in f0.keys() | f1.keys() if f0.get(n) != f1.get(n)}
    if i0 != i1:
        changed.add("imports")
    if o0 != o1:
        changed.add("other")
    return changed


def _validate_snippet(path: Path, tree: ast.Module, name: str) -> None:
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


def target(snippet_path: str | Path) -> str:
    """The function a mutant or alternative changes, from its docstring."""
    return _parse(snippet_path)["target"]


def description(snippet_path: str | Path) -> str:
    """The rest of the docstring: what the bug (or the difference) is."""
    return " ".join(_parse(snippet_path)["description"].split())
