"""The workbook's notebook cells: the one builder of every cell nbgrader reads.

``notebooks/build.py`` (from ``notebooks/text/``) and the tests build their
notebooks with these cells: one set of grade ids, one way of writing a cell:

=====================  ==========================  ==========================================
cell                   grade id                    nbgrader
=====================  ==========================  ==========================================
answer of NAME         ``answer-NAME``             solution (students write here)
visible check of NAME  ``check-NAME``              read-only
grader's cases         ``tests-NAME``              autograded, worth ``POINTS[NAME]``
  (bonus function)     ``bonus-NAME``              autograded, worth ``BONUS_POINTS[NAME]``
question ID            ``ID-question``             read-only markdown: the question
answer to question ID  ``ID``                      manually graded markdown (model answer)
  (bonus question)     ``bonus-...``               the same, its points counted apart
other code             ``NOTEBOOK-N``              read-only
=====================  ==========================  ==========================================

Solutions come from ``autograder/reference/NAME.py`` (``answer_source``), written once.
"""
from __future__ import annotations

import inspect
import re
import textwrap

import nbformat

from kinlib import assignment
from kinlib.assignment import ALL_FUNCTION_NAMES

from ..grader.cases import BONUS_POINTS, POINTS, points_of
from ..grader.reference_source import reference_body


def answer_id(name: str) -> str:
    return f"answer-{name}"


def tests_id(name: str) -> str:
    """``tests-NAME`` for the functions of ``POINTS``, ``bonus-NAME`` for the bonus ones
    (so that the cells of the 100 points are exactly the ``tests-`` cells)."""
    return f"{'bonus' if name in BONUS_POINTS else 'tests'}-{name}"


def _known(name: str, who: str):
    if name not in ALL_FUNCTION_NAMES:
        raise ValueError(f"{who}: unknown assignment function {name!r}")


def with_nbgrader(cell, grade_id: str, *, solution=False, grade=False, locked=False, points=None):
    """``cell`` with nbgrader's metadata (schema 3)."""
    cell.metadata["nbgrader"] = {"grade": grade, "solution": solution, "locked": locked,
                                 "grade_id": grade_id, "schema_version": 3}
    if points is not None:
        cell.metadata["nbgrader"]["points"] = points
    return cell


# ---- the reference, as students write it ----------------------------------------

def answer_source(name: str) -> str:
    """An answer cell: ``@student``, the stub's signature and docstring (the spec),
    and the reference's body between nbgrader's solution markers."""
    stub = getattr(assignment, name)
    signature = f"def {name}{inspect.signature(stub)}:"
    docstring = textwrap.indent(f'"""{inspect.getdoc(stub)}\n"""', "    ")
    body = textwrap.indent(reference_body(name), "    ")
    return (f"@student\n{signature}\n{docstring}\n"
            f"    ### BEGIN SOLUTION\n{body}\n    ### END SOLUTION")


# ---- cells ----------------------------------------------------------------------

def check_source(name: str) -> str:
    """The visible check (the semicolon keeps IPython from echoing its count)."""
    return f"check({name!r});  # the visible cases; the grader has more"


def test_cell_source(name: str) -> str:
    """Source of the autograded test cell of ``name``: a comment and a visible call.

    The same in the source notebooks, the release and a submission: it has no
    ``### BEGIN HIDDEN TESTS`` part, so nbgrader's release leaves it as it is
    and the checksum nbgrader stores at ``generate_assignment`` is that of the
    student's copy (an untouched cell autogrades without a "checksum has
    changed" warning). ``kinlib.hidden_checks.hidden_checks`` only says, on
    a student's machine, that the grader's cases run when the TA grades; at
    autograde ``nbgrader_test_cells.GraderCases`` replaces the call with the
    grader's. The cell imports the hook itself (a name defined in another
    cell cannot stand in for it); the CLI keeps the import (the sandboxed
    child has ``kinlib``) and drops the call, an expression.
    """
    _known(name, "test_cell_source")
    return (f"# {name}: the grader's cases ({points_of(name)} points)\n"
            "from kinlib.hidden_checks import hidden_checks\n"
            f'hidden_checks("{name}", {name})')


def answer_cell(name: str):
    return with_nbgrader(nbformat.v4.new_code_cell(answer_source(name)), answer_id(name),
                         solution=True)


def check_cell(name: str):
    return with_nbgrader(nbformat.v4.new_code_cell(check_source(name)), f"check-{name}",
                         locked=True)


def tests_cell(name: str):
    points = BONUS_POINTS[name] if name in BONUS_POINTS else POINTS[name]
    return with_nbgrader(nbformat.v4.new_code_cell(test_cell_source(name)), tests_id(name),
                         grade=True, locked=True, points=points)


def code_cell(source: str, grade_id: str):
    return with_nbgrader(nbformat.v4.new_code_cell(source), grade_id, locked=True)


QUESTION = re.compile(r"^\*\*(?P<question>.+?)\*\*\s*(?P<answer>.*)$", re.S)


def question_cells(grade_id: str, points: float, text: str, bonus: bool = False) -> list:
    """A question: a read-only markdown cell with the question (it survives the
    release), then the manually graded answer cell holding the model answer
    (nbgrader replaces it with "YOUR ANSWER HERE" for students).

    ``text`` is ``**the question** the model answer``. A ``bonus`` question
    (notebook 08) says so, and its ``grade_id`` starts with ``bonus-`` (as
    the bonus functions' cells do), so its points are counted apart.
    """
    match = QUESTION.match(text.strip())
    if match is None or not match.group("answer").strip():
        raise ValueError(f"question {grade_id}: expected '**question** model answer', got {text[:60]!r}")
    if bonus != grade_id.startswith("bonus-"):
        raise ValueError(f"question {grade_id}: the id of a question must start with 'bonus-' "
                         "exactly when it is in the bonus notebook")
    kind = "Bonus question" if bonus else "Question"
    question = (f"**{kind} ({points:g} points).** {match.group('question').strip()}\n\n"
                "*Answer in the cell below.*")
    return [with_nbgrader(nbformat.v4.new_markdown_cell(question), f"{grade_id}-question", locked=True),
            with_nbgrader(nbformat.v4.new_markdown_cell(match.group("answer").strip()), grade_id,
                          solution=True, grade=True, points=float(points))]
