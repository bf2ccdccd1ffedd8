"""The one table of the assignment functions (kinlib/assignment/functions.py) and what derives from it."""
import dataclasses

import pytest
from conftest import REPO

from autograder import reference
from autograder.grader import cases
from kinlib import assignment
from kinlib.assignment import functions, readme_tables
from kinlib.assignment._not_written import message


def test_every_list_of_the_functions_is_the_tables_in_its_order():
    names = [f.name for f in functions.FUNCTIONS]
    assert list(assignment.ALL_FUNCTION_NAMES) == names
    assert list(assignment.FUNCTION_NAMES) == [f.name for f in functions.FUNCTIONS if not f.bonus]
    assert list(assignment.BONUS_FUNCTION_NAMES) == [f.name for f in functions.FUNCTIONS if f.bonus]
    assert reference.__all__ == list(assignment.FUNCTION_NAMES)
    assert list(cases.POINTS) == list(assignment.FUNCTION_NAMES)
    assert list(cases.BONUS_POINTS) == list(assignment.BONUS_FUNCTION_NAMES)
    assert reference.BUILDS_ON == {f.name: f.builds_on for f in functions.FUNCTIONS}


def test_points_and_notebooks_come_from_the_table():
    for function in functions.FUNCTIONS:
        assert cases.points_of(function.name) == function.points
        assert message(function.name).endswith(f"notebooks/{function.notebook}")
        text = REPO / "notebooks" / "text" / (function.notebook.split("/")[-1].replace(".ipynb", ".txt"))
        assert text.is_file(), function.notebook   # the notebook's text, from which build.py builds it
    assert sum(cases.POINTS.values()) == functions.ASSIGNMENT_TOTAL == 100


def test_every_function_has_its_stub_reference_and_cases_module():
    for function in functions.FUNCTIONS:
        assert getattr(assignment, function.name).__module__ == f"kinlib.assignment.{function.name}"
        assert getattr(reference, function.name).__module__ == f"autograder.reference.{function.name}"
        assert cases.MODULES[function.name].__name__ == f"autograder.grader.cases.{function.name}"


def test_a_table_that_contradicts_itself_is_refused_naming_the_file():
    first, *rest = functions.FUNCTIONS
    with pytest.raises(ValueError, match="functions.py.*add up to 101"):
        functions.check([dataclasses.replace(first, points=first.points + 1), *rest])
    with pytest.raises(ValueError, match="functions.py.*twice"):
        functions.check([first, first, *rest])
    with pytest.raises(ValueError, match="functions.py.*builds_on names"):
        functions.check([dataclasses.replace(first, builds_on=("no_such_function",)), *rest])


def test_the_readmes_tables_are_written_from_the_table():
    text = (REPO / "README.md").read_text(encoding="utf-8")
    assert readme_tables.with_tables(text) == text, "README.md is stale: run make readme-tables"
    for function in functions.FUNCTIONS:
        if not function.bonus:
            assert f"| `{function.name}(" in text and f"| {function.points} |" in text


def test_a_stale_readme_table_is_rewritten_and_missing_markers_are_named():
    text = (REPO / "README.md").read_text(encoding="utf-8")
    stale = text.replace("| (4,4) | 8 |", "| (4,4) | 9 |")
    assert stale != text and readme_tables.with_tables(stale) == text
    with pytest.raises(ValueError, match="README.md: the markers <!-- functions-table:start -->"):
        readme_tables.with_tables(text.replace("<!-- functions-table:start -->", ""))
