"""Every case module states its tolerances in one shape (autograder/grader/cases/common.py, "tolerances")."""
import ast

import pytest
from conftest import REPO

from autograder.distribute import visible
from autograder.grader.cases import MODULES


@pytest.mark.parametrize("name", sorted(MODULES))
def test_relative_tolerance_is_one_non_negative_number_per_output_argued_where_it_is_set(name):
    tolerance = MODULES[name].RELATIVE_TOLERANCE
    assert isinstance(tolerance, dict) and tolerance, name
    assert all(isinstance(output, str) and isinstance(value, float) and value >= 0.0
               for output, value in tolerance.items()), tolerance
    path = REPO / "autograder" / "grader" / "cases" / f"{name}.py"
    lines = path.read_text(encoding="utf-8").splitlines()
    where = next(i for i, line in enumerate(lines) if line.startswith("RELATIVE_TOLERANCE = "))
    assert lines[where - 1].startswith("#"), f"{path}: RELATIVE_TOLERANCE without the comment that argues it"
    assert isinstance(ast.parse(lines[where]).body[0].value, ast.Dict), f"{path}: not a dict literal"


def test_the_visible_checks_take_the_largest_tolerance_of_a_function():
    assert visible.relative_tolerance("end_effectors_objective_and_gradient") == 1e-6
    assert visible.relative_tolerance("euler_angles_to_transform") == 1e-12
    assert visible.relative_tolerance("line_search") == 0.0
