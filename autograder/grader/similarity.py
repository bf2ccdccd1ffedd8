"""Similarity hints between submissions: for a human to read, never a verdict, never scored.

``python -m autograder summary OUT`` compares the answers of every pair of
graded submissions, function by function, and lists the much-alike pairs in
``OUT/similarity.csv`` and its report. Nothing here changes a score.

The method is winnowing (Schleimer, Wilkerson and Aiken 2003, as MOSS):
``normalised_tokens`` (names bound by the function become ``V``, numbers ``N``,
strings ``S``), ``fingerprints`` of runs of ``K`` tokens in windows of ``W``,
the released stub's and common (``COMMON``) fingerprints dropped, and a pair
listed by ``similar_pairs`` where the Jaccard index is at least ``THRESHOLD``.
All pairs are compared (O(n²)); the order is fixed, so two runs give the
same file.
Design notes: docs/internals.md, section autograder/grader/similarity.py.
"""
from __future__ import annotations

import ast
import hashlib
import inspect
import io
import keyword
import textwrap
import tokenize
from dataclasses import dataclass
from itertools import combinations

from kinlib import assignment
from kinlib.assignment import ALL_FUNCTION_NAMES

from .spreadsheet import csv_text

K = 8                  # tokens in a k-gram
W = 4                  # k-gram hashes in a winnowing window
COMMON = 10            # a fingerprint in more answers than this is common code
MIN_FINGERPRINTS = 8   # fewer left after the boilerplate: too short to compare
THRESHOLD = 0.6        # Jaccard index from which a pair is listed

CSV_HEADER = ["student_a", "student_b", "function", "score", "shared", "fingerprints_a", "fingerprints_b"]


@dataclass(frozen=True)
class Hint:
    """Two submissions whose answers to ``function`` are alike (``score``, 0 to 1)."""
    a: str
    b: str
    function: str
    score: float
    shared: int
    size_a: int
    size_b: int


# ---- one answer -----------------------------------------------------------------

def answer_function(code: str, name: str) -> ast.FunctionDef | None:
    """The last top-level ``def name`` of ``code``, or None."""
    try:
        tree = ast.parse(code)
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        return None
    found = [node for node in tree.body if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
             and node.name == name]
    return found[-1] if found else None


def _bound_names(function) -> set[str]:
    """Names the function binds: parameters, assignment, loop, ``with``, ``except``
    and comprehension targets, nested functions, classes and imports."""
    bound = set()
    for node in ast.walk(function):
        if isinstance(node, ast.arg):
            bound.add(node.arg)
        elif isinstance(node, ast.Name) and isinstance(node.ctx, (ast.Store, ast.Del)):
            bound.add(node.id)
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) and node is not function:
            bound.add(node.name)
        elif isinstance(node, ast.ExceptHandler) and node.name:
            bound.add(node.name)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            bound.update((alias.asname or alias.name).split(".")[0] for alias in node.names)
    return bound


def _docstring_lines(function) -> set[int]:
    body = function.body
    if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
            and isinstance(body[0].value.value, str):
        return set(range(body[0].lineno, body[0].end_lineno + 1))
    return set()


SKIPPED_TOKENS = {tokenize.COMMENT, tokenize.NL, tokenize.ENCODING, tokenize.ENDMARKER}


def normalised_tokens(code: str, name: str) -> list[str]:
    """The tokens of the answer ``def name`` in ``code``, normalised (see the module's
    docstring); [] when there is no such function or it cannot be read."""
    function = answer_function(code, name)
    if function is None:
        return []
    first = function.decorator_list[0].lineno if function.decorator_list else function.lineno
    text = textwrap.dedent("\n".join(code.splitlines()[first - 1:function.end_lineno])) + "\n"
    bound, docstring = _bound_names(function), {n - first + 1 for n in _docstring_lines(function)}
    tokens, previous = [], ""
    try:
        for token in tokenize.generate_tokens(io.StringIO(text).readline):
            if token.type in SKIPPED_TOKENS or token.start[0] in docstring \
                    and token.type in (tokenize.STRING, tokenize.NEWLINE):
                continue
            if token.type == tokenize.NAME and not keyword.iskeyword(token.string):
                word = "V" if token.string in bound and previous != "." else token.string
            elif token.type == tokenize.NUMBER:
                word = "N"
            elif token.type == tokenize.STRING:
                word = "S"
            elif token.type == tokenize.NEWLINE:
                word = ";"
            elif token.type == tokenize.INDENT:
                word = "{"
            elif token.type == tokenize.DEDENT:
                word = "}"
            else:
                word = token.string
            tokens.append(word)
            previous = token.string
    except (tokenize.TokenError, IndentationError, SyntaxError):
        return []
    return tokens


def _hash(gram) -> int:
    return int.from_bytes(hashlib.blake2b("\x1f".join(gram).encode(), digest_size=8).digest(), "big")


def fingerprints(tokens: list[str], k: int = K, window: int = W) -> set[int]:
    """Winnowing: of each ``window`` consecutive k-gram hashes the smallest (a set:
    where it was does not matter here). Fewer tokens than one window spans: the
    hash of them all."""
    hashes = [_hash(tokens[i:i + k]) for i in range(len(tokens) - k + 1)]
    if len(hashes) < window:
        return {_hash(tokens)} if tokens else set()
    return {min(hashes[start:start + window]) for start in range(len(hashes) - window + 1)}


def released_stub(name: str) -> str:
    """The function's answer cell as released: ``@student``, signature, docstring, ``raise NotImplementedError()``."""
    stub = getattr(assignment, name)
    return (f"@student\ndef {name}{inspect.signature(stub)}:\n    \"\"\"{inspect.getdoc(stub)}\n    \"\"\"\n"
            "    # YOUR CODE HERE\n    raise NotImplementedError()\n")


def answers_of(source) -> dict[str, str]:
    """``{function: code}`` of the answer functions a ``Source`` (read_submission) loads:
    for each, the last statement that defines it (the one that wins when loaded)."""
    answers = {}
    for statement in source.statements:
        for name in statement.defines:
            if name in ALL_FUNCTION_NAMES and answer_function(statement.code, name) is not None:
                answers[name] = statement.code
    return answers


# ---- a class -------------------------------------------------------------------

def similar_pairs(answers: dict[str, dict[str, str]], threshold: float = THRESHOLD,
                  common: int = COMMON, min_fingerprints: int = MIN_FINGERPRINTS) -> list[Hint]:
    """The hints for ``answers`` (``{submission: {function: code}}``), best first.

    See the module's docstring for the method and the defaults."""
    hints = []
    names = sorted(answers)
    for function in ALL_FUNCTION_NAMES:
        boilerplate = fingerprints(normalised_tokens(released_stub(function), function))
        prints = {name: fingerprints(normalised_tokens(answers[name][function], function)) - boilerplate
                  for name in names if function in answers[name]}
        counts = {}
        for found in prints.values():
            for fingerprint in found:
                counts[fingerprint] = counts.get(fingerprint, 0) + 1
        widespread = {fingerprint for fingerprint, count in counts.items() if count > common}
        kept = {name: found - widespread for name, found in prints.items()}
        kept = {name: found for name, found in kept.items() if len(found) >= min_fingerprints}
        for a, b in combinations(sorted(kept), 2):
            shared = len(kept[a] & kept[b])
            if not shared:
                continue
            score = shared / len(kept[a] | kept[b])
            if score >= threshold:
                hints.append(Hint(a, b, function, round(score, 4), shared, len(kept[a]), len(kept[b])))
    return sorted(hints, key=lambda h: (-h.score, h.a, h.b, ALL_FUNCTION_NAMES.index(h.function)))


def similarity_csv(hints: list[Hint]) -> str:
    """OUT/similarity.csv: one row per hint (``spreadsheet.csv_text``: no cell runs as a formula)."""
    return csv_text([CSV_HEADER] + [[h.a, h.b, h.function, f"{h.score:.4f}", h.shared, h.size_a, h.size_b]
                                    for h in hints])


def report_lines(hints: list[Hint], compared: int, unread: list[str], threshold: float = THRESHOLD) -> list[str]:
    """The summary report's section on similarity (a human reads both answers)."""
    lines = ["similar answers (for a human to read; not a verdict, never scored):",
             f"  {compared} submissions compared function by function (winnowed token "
             f"fingerprints, variable names ignored; see autograder/grader/similarity.py); pairs with "
             f"a function at Jaccard index >= {threshold:g}:"]
    pairs = {}
    for h in hints:
        pairs.setdefault((h.a, h.b), []).append(h)
    if not pairs:
        lines.append("  none")
    for (a, b), found in sorted(pairs.items(), key=lambda item: (-max(h.score for h in item[1]), item[0])):
        lines.append(f"  {a} ~ {b}: " + ", ".join(f"{h.function} {h.score:.2f}" for h in found))
    if unread:
        lines.append(f"  not compared (their source could not be read again): {', '.join(unread)}")
    return lines
