"""Module docstrings stay short and comment blocks say why (issue 28).

A module docstring is its contract: what the module does, its entry points
and what it assumes, in at most 20 lines; the long design text lives in
docs/internals.md. A comment block longer than 8 lines is an essay the reader
skims past: it belongs in a docstring or in docs/. Every .py file git tracks is
checked; ``NOT_YET_SHORT`` would name a file allowed to stay long for now (none is).
"""
import ast
import subprocess
import tokenize

import pytest

from conftest import REPO

MAX_DOCSTRING_LINES = 20
MAX_COMMENT_BLOCK_LINES = 8

def tracked_python_files() -> list[str]:
    """Every .py file git tracks in the repository (every .py under it outside hidden
    folders and build/, where this is no git checkout)."""
    try:
        listed = subprocess.run(["git", "ls-files", "*.py"], cwd=REPO, capture_output=True,
                                text=True, check=True).stdout.split()
    except (OSError, subprocess.CalledProcessError):
        listed = [str(path.relative_to(REPO)) for path in REPO.rglob("*.py")
                  if not any(part.startswith(".") or part == "build"
                             for part in path.relative_to(REPO).parts)]
    return sorted(name for name in listed if (REPO / name).is_file())


FILES = tracked_python_files()

# Still long: each is expected to fail (strict), so shortening one makes its entry go.
NOT_YET_SHORT: dict[str, str] = {}


def checked(kind: str) -> list:
    """``FILES`` as parameters, the ones still long in ``kind`` marked as expected to fail."""
    still_long = pytest.mark.xfail(strict=True, reason=f"{kind} not shortened yet (issue 28)")
    return [pytest.param(name, marks=still_long) if NOT_YET_SHORT.get(name) == kind else name
            for name in FILES]


def docstring_lines(path) -> int:
    """Lines of the module docstring, its quotes included (0 without one)."""
    module = ast.parse(path.read_text())
    first = module.body[0] if module.body else None
    if not (isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant)
            and isinstance(first.value.value, str)):
        return 0
    return first.end_lineno - first.lineno + 1


def comment_blocks(path) -> list[tuple[int, int]]:
    """(first line, length) of each run of consecutive lines that hold only a comment."""
    with tokenize.open(path) as source:
        tokens = list(tokenize.generate_tokens(source.readline))
    code_lines = {row for token in tokens
                  if token.type not in (tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE,
                                        tokenize.INDENT, tokenize.DEDENT, tokenize.ENDMARKER)
                  for row in range(token.start[0], token.end[0] + 1)}
    comment_only = sorted(token.start[0] for token in tokens
                          if token.type == tokenize.COMMENT and token.start[0] not in code_lines
                          and not token.string.startswith("#!"))
    blocks = []
    for row in comment_only:
        if blocks and blocks[-1][0] + blocks[-1][1] == row:
            blocks[-1] = (blocks[-1][0], blocks[-1][1] + 1)
        else:
            blocks.append((row, 1))
    return blocks


@pytest.mark.parametrize("name", checked("docstring"))
def test_the_module_docstring_is_at_most_20_lines(name):
    lines = docstring_lines(REPO / name)
    assert lines <= MAX_DOCSTRING_LINES, f"{name}: module docstring of {lines} lines"


@pytest.mark.parametrize("name", checked("comment"))
def test_no_comment_block_is_longer_than_8_lines(name):
    long = [(row, length) for row, length in comment_blocks(REPO / name)
            if length > MAX_COMMENT_BLOCK_LINES]
    assert not long, f"{name}: comment blocks (line, length) {long}"


def test_the_checker_counts_a_long_docstring_and_a_long_comment_block(tmp_path):
    sample = tmp_path / "sample.py"
    sample.write_text('"""One.\n' + "line\n" * 20 + '"""\nx = 1  # code\n' + "# why\n" * 9
                      + "y = 2\n")
    assert docstring_lines(sample) == 22
    assert comment_blocks(sample) == [(24, 9)]


@pytest.mark.parametrize("name", [n for n in FILES if "section " + n + "." in (REPO / n).read_text()])
def test_a_pointer_to_docs_internals_names_a_section_there(name):
    sections = [line[3:] for line in (REPO / "docs/internals.md").read_text().splitlines()
                if line.startswith("## ")]
    assert name in sections, f"{name} points to docs/internals.md, which has no section {name}"


def test_every_file_not_yet_short_is_a_tracked_python_file():
    gone = sorted(set(NOT_YET_SHORT) - set(FILES))
    assert not gone, f"NOT_YET_SHORT names files that are no longer tracked: {gone}"
