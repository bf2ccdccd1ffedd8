"""Module docstrings stay short and comment blocks say why (issue 28).

A module docstring is its contract: what the module does, its entry points
and what it assumes, in at most 20 lines; the long design text lives in
docs/internals.md. A comment block longer than 8 lines is an essay the reader
skims past: it belongs in a docstring or in docs/. ``FILES`` lists the modules
checked so far; the lead extends it to every file.
"""
import ast
import tokenize

import pytest

from conftest import REPO

MAX_DOCSTRING_LINES = 20
MAX_COMMENT_BLOCK_LINES = 8

FILES = [
    "autograder/grader/nbgrader_checks.py",
    "autograder/grader/summary.py",
    "kinlib/conventions.py",
    "autograder/grader/sandbox_kernel.py",
    "autograder/lab/native/__init__.py",
    "autograder/lab/jacobians.py",
    "autograder/grader/submission.py",
    "autograder/grader/similarity.py",
    "autograder/grader/spreadsheet.py",
    "autograder/lab/solvers.py",
    "autograder/grader/budget_cache.py",
    "autograder/lab/native/checks.py",
    "autograder/lab/interpolation.py",
    "autograder/lab/native/library.py",
    "notebooks/build.py",
    "kinlib/export_gif.py",
    "kinlib/hidden_checks.py",
    "kinlib/random_skeleton.py",
    "autograder/lab/readme_gifs.py",
    "autograder/grader/budgets.py",
    "autograder/lab/exact_ik.py",
    "autograder/lab/compiled_ik.py",
    "autograder/grader/sandbox_check.py",
    "tests/submissions/check_corpus.py",
    "tests/benchmarks/bench_peers.py",
    "tests/distribute/test_gradescope_clean_root.py",
    "tests/benchmarks/bench_ik.py",
    "tests/benchmarks/bench_lecture.py",
    "tests/mutation.py",
    "tests/workbook_runs.py",
    "tests/submissions/build.py",
    "tests/workbook/test_student_robot.py",
    "tests/benchmarks/bench_blank_autograde.py",
    "tests/benchmarks/bench_kinematics.py",
    "tests/grader/test_one_scale.py",
    "autograder/distribute/course.py",
    "autograder/distribute/gradescope/build.py",
    "autograder/distribute/jupyterhub_course.py",
    "autograder/grader/nbgrader_export.py",
    "autograder/grader/nbgrader_test_cells.py",
    "autograder/distribute/preflight.py",
    "autograder/distribute/release.py",
    "autograder/distribute/workbook_cells.py",
    "autograder/grader/written.py",
    "autograder/grader/cases/__init__.py",
    "autograder/grader/cases/catmull_rom_interpolation.py",
    "autograder/grader/cases/line_search.py",
    "autograder/grader/cases/common.py",
    "data/generate_rigs.py",
    "kinlib/workbook.py",
    "tests/reference_oracles.py",
]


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


@pytest.mark.parametrize("name", FILES)
def test_the_module_docstring_is_at_most_20_lines(name):
    lines = docstring_lines(REPO / name)
    assert lines <= MAX_DOCSTRING_LINES, f"{name}: module docstring of {lines} lines"


@pytest.mark.parametrize("name", FILES)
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
