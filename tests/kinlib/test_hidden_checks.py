"""The test cells' call (``kinlib.hidden_checks``) and autograde's ``GraderCases``.

The released test cell grades nothing; ``nbgrader autograde`` puts the
grader's call into it (``autograder.grader.nbgrader_test_cells``). The real
nbgrader runs are in tests/workbook/test_student_robot.py (an untouched release logs no
checksum warning, an edited test cell is put back) and tests/distribute/test_release.py
(the source scores full marks, the release 0).
"""
import nbformat
import pytest
from nbgrader.converters.autograde import Autograde
from traitlets.config import Config

from autograder.distribute import workbook_cells
from autograder.grader import nbgrader_checks, nbgrader_test_cells
from autograder.grader.cases import BONUS_POINTS, POINTS
from autograder.grader.nbgrader_test_cells import GraderCases, autograde_source, function_of
from kinlib.hidden_checks import hidden_checks


def test_on_a_students_machine_the_call_prints_one_line_and_gives_no_score(monkeypatch, capsys):
    monkeypatch.delenv("NBGRADER_EXECUTION", raising=False)
    assert hidden_checks("forward_kinematics", lambda skeleton: None) is None
    assert capsys.readouterr().out.splitlines() == [
        "forward_kinematics: the grader's cases run when your TA grades the workbook; "
        "the check above runs the visible ones"]


def test_autograding_without_the_graders_call_fails_the_cell_rather_than_give_full_points(monkeypatch):
    # nbgrader gives full points to a test cell that prints nothing: a course whose
    # nbgrader did not put the grader's call in must not turn every cell into full marks.
    monkeypatch.setenv("NBGRADER_EXECUTION", "autograde")
    with pytest.raises(RuntimeError, match="not graded: .* nbgrader_config.py lacks it"):
        hidden_checks("forward_kinematics", lambda skeleton: None)


def _test_cell(name):
    return nbformat.from_dict(workbook_cells.tests_cell(name))


@pytest.mark.parametrize("name", sorted(POINTS) + sorted(BONUS_POINTS))
def test_grader_cases_gives_each_test_cell_the_graders_call(name):
    cell = _test_cell(name)
    released = cell.source
    assert function_of(cell) == name and "nbgrader_checks" not in released
    cell, _ = GraderCases().preprocess_cell(cell, {}, 0)
    assert cell.source == autograde_source(name, released.splitlines()[0])
    assert cell.source.splitlines()[-1] == (
        f'importlib.import_module("autograder.grader.nbgrader_checks").points("{name}", {name})')


def test_grader_cases_leaves_every_other_cell_alone():
    check = nbformat.from_dict(workbook_cells.check_cell("forward_kinematics"))
    answer = nbformat.from_dict(workbook_cells.answer_cell("forward_kinematics"))
    question = nbformat.from_dict(workbook_cells.question_cells("fk-why", 2, "**Why?** Because.")[1])
    unknown = _test_cell("forward_kinematics")
    unknown.metadata.nbgrader["grade_id"] = "tests-no_such_function"
    for cell in (check, answer, question, unknown):
        before = cell.source
        assert function_of(cell) is None
        assert GraderCases().preprocess_cell(cell, {}, 0)[0].source == before


def test_the_graders_call_scores_the_cell_like_the_cli(capsys):
    def line_search(f, proj_z, z, dz, max_step):
        raise NotImplementedError()
    namespace = {"line_search": line_search}
    exec(compile(autograde_source("line_search", "# line_search"), "<cell>", "exec"), namespace)
    source = autograde_source("line_search").splitlines()[-1]
    assert eval(source, namespace) == nbgrader_checks.points("line_search", line_search) == 0.0
    assert "line_search is not written yet" in capsys.readouterr().out


def test_the_course_config_is_nbgraders_autograde_list_with_grader_cases_first():
    # an nbgrader whose own list changes must be noticed here, not by a course whose
    # autograde silently lost SaveAutoGrades
    defaults = Autograde.class_traits()["autograde_preprocessors"].default()
    names = [f"{item.__module__.split('.')[0]}.preprocessors.{item.__name__}" for item in defaults]
    assert list(nbgrader_test_cells.NBGRADER_AUTOGRADE_PREPROCESSORS) == names
    config = Config()
    exec(nbgrader_test_cells.config_lines(), {"c": config})
    assert config.Autograde.autograde_preprocessors == [nbgrader_test_cells.GRADER_CASES, *names]
