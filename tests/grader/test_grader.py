"""The grader gives 100 to a correct submission, 0 to the stubs, and the CLI behaves."""
import csv
import json
import subprocess
import sys

import nbformat
import pytest

from autograder.grader.cases import POINTS, all_cases
from autograder.grader.grade import grade_submission
from autograder.grader.written import written_max_score, written_text
from conftest import REPO
from reference_submission import reference_submission_text, write_reference_submission


@pytest.fixture(scope="module")
def correct(tmp_path_factory):
    return write_reference_submission(tmp_path_factory.mktemp("correct") / "correct.py")


@pytest.fixture(scope="module")
def correct_report(correct):
    return grade_submission(correct)


def test_points_add_up_to_100_and_every_function_has_cases():
    cases = all_cases()
    assert sum(POINTS.values()) == 100
    for function, function_cases in cases.items():
        assert len(function_cases) >= 3, function
        assert abs(sum(c.points for c in function_cases) - POINTS[function]) < 1e-9
        assert len({c.id for c in function_cases}) == len(function_cases)


def test_with_the_course_rigs_every_function_has_at_least_four_cases(course_data):
    for function, function_cases in all_cases().items():
        assert len(function_cases) >= 4, function


def test_correct_submission_scores_100(correct_report):
    failed = [(c.id, c.feedback) for c in correct_report.cases if not c.passed]
    assert failed == []
    assert correct_report.score == correct_report.max_score == 100
    assert correct_report.by_function() == {name: (p, p) for name, p in POINTS.items()}


def test_results_json_has_gradescope_fields(correct_report):
    results = correct_report.gradescope()
    assert results["score"] == 100 and results["max_score"] == 100
    assert json.loads(json.dumps(results)) == results
    for test in results["tests"]:
        assert set(test) >= {"name", "score", "max_score", "output", "visibility"}
        assert test["visibility"] in ("visible", "after_published")
    assert abs(sum(t["max_score"] for t in results["tests"]) - 100) < 1e-4


def test_student_stubs_score_0_and_say_which_notebook(tmp_path):
    stubs = tmp_path / "stubs.py"
    stubs.write_text("from kinlib.assignment import *\n")
    report = grade_submission(stubs, functions=["euler_angles_to_transform", "line_search"])
    assert report.score == 0
    assert all("NotImplementedError" in c.feedback for c in report.cases)
    assert any("02-bones-and-euler-angles.ipynb" in c.feedback for c in report.cases)


def test_missing_functions_cost_only_their_points(tmp_path):
    text = reference_submission_text().replace("def line_search(", "def line_search_renamed(")
    path = tmp_path / "partial.py"
    path.write_text(text)
    report = grade_submission(path, functions=["line_search", "projected_gradient_descent"])
    assert report.by_function()["line_search"] == (0, POINTS["line_search"])
    assert report.by_function()["projected_gradient_descent"] == (POINTS["projected_gradient_descent"],) * 2
    assert "does not define line_search" in report.problems["line_search"]


def _notebook(cells):
    notebook = nbformat.v4.new_notebook()
    notebook.cells = cells
    return notebook


def test_notebook_submission_grades_only_definitions(tmp_path):
    answer = nbformat.v4.new_code_cell(reference_submission_text())
    answer.metadata["nbgrader"] = {"solution": True, "grade": False, "grade_id": "answers"}
    notebook = _notebook([
        nbformat.v4.new_markdown_cell("# My workbook"),
        nbformat.v4.new_code_cell("%matplotlib inline\nimport numpy as np"),
        answer,
        nbformat.v4.new_code_cell("view = RigView(rig)\nraise RuntimeError('widgets are not graded')"),
        nbformat.v4.new_code_cell("def broken(:\n    pass"),
    ])
    path = tmp_path / "workbook.ipynb"
    nbformat.write(notebook, path)
    report = grade_submission(path, functions=["euler_angles_to_transform", "forward_kinematics"])
    assert report.score == report.max_score == 20
    assert any("syntax error" in w for w in report.warnings)


def test_folder_of_notebooks_is_one_submission(tmp_path):
    text = reference_submission_text()
    split = text.index("def forward_kinematics")
    folder = tmp_path / "student"
    folder.mkdir()
    nbformat.write(_notebook([nbformat.v4.new_code_cell(text[:split])]), folder / "02-euler.ipynb")
    nbformat.write(_notebook([nbformat.v4.new_code_cell("import numpy as np\n" + text[split:])]),
                   folder / "03-fk.ipynb")
    report = grade_submission(folder, functions=["euler_angles_to_transform", "transformed_tips"])
    assert report.score == report.max_score == 16


def test_same_seed_gives_same_cases_and_another_seed_other_random_cases():
    first, again, other = all_cases(1), all_cases(1), all_cases(2)
    pose = lambda cases: [c.args for c in cases["forward_kinematics"] if "random-forest" in c.id]  # noqa: E731
    assert [c.id for c in first["forward_kinematics"]] == [c.id for c in other["forward_kinematics"]]
    assert repr(pose(first)) == repr(pose(again)) != repr(pose(other))


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "autograder", *args], cwd=REPO,
                          capture_output=True, text=True, timeout=600)


def test_cli_help_explains_the_options():
    result = _cli("grade", "--help")
    assert result.returncode == 0
    for word in ("SUBMISSION", "--out", "--workers", "--seed", "results.json", "grades.csv"):
        assert word in result.stdout


def test_cli_writes_results_and_csv_and_exits_0_whatever_the_scores(tmp_path, correct):
    empty = tmp_path / "empty.py"
    empty.write_text("x = 1\n")
    result = _cli("grade", str(correct), str(empty), "--out", str(tmp_path / "out"), "--workers", "2")
    assert result.returncode == 0, result.stderr
    scores = {row["submission"]: float(row["automatic_score"])
              for row in csv.DictReader(open(tmp_path / "out" / "grades.csv"))}
    assert scores == {"correct": 100.0, "empty": 0.0}
    results = json.loads((tmp_path / "out" / "empty" / "results.json").read_text())
    assert results["score"] == 0 and results["max_score"] == 100
    assert "total" in result.stdout


def test_cli_refuses_a_missing_submission(tmp_path):
    result = _cli("grade", str(tmp_path / "nothing.py"), "--out", str(tmp_path / "out"))
    assert result.returncode == 2
    assert "nothing.py" in result.stderr


def test_answer_cells_keep_their_assignments_other_cells_only_definitions_and_constants(tmp_path):
    text = reference_submission_text()
    answer = nbformat.v4.new_code_cell(text.replace("import numpy as np\n", "import numpy as np\nIDENTITY = np.eye(4)\n", 1).replace(
        "    T = np.eye(4)\n    T[:3, :3]", "    T = IDENTITY.copy()\n    T[:3, :3]"))
    answer.metadata["nbgrader"] = {"solution": True, "grade": False, "grade_id": "answer"}
    demo = nbformat.v4.new_code_cell("SCALE = rig.V.max()\nprint('a demo cell that must not run')")
    path = tmp_path / "with-constant.ipynb"
    nbformat.write(_notebook([answer, demo]), path)
    from autograder.grader.submission import read_submission
    source = read_submission(path).text
    assert "IDENTITY = np.eye(4)" in source and "SCALE" not in source and "print" not in source
    report = grade_submission(path, functions=["euler_angles_to_transform"])
    assert report.score == report.max_score == 8


def test_cases_are_the_same_with_or_without_the_course_rigs(monkeypatch):
    from autograder.grader.cases import common
    with_course = all_cases()
    monkeypatch.setattr(common, "COURSE_DATA", REPO / "no-such-folder")
    without = all_cases()
    for function, cases in with_course.items():
        kept = [c for c in cases if "course-" not in c.id]
        assert [c.id for c in kept] == [c.id for c in without[function]]
        if function not in ("line_search", "projected_gradient_descent"):  # callables repr by address
            assert repr([c.args for c in kept]) == repr([c.args for c in without[function]])
        assert not any(c.visible for c in cases if "course-" in c.id)


def test_results_output_opens_with_the_score_and_one_line_per_function(correct_report):
    lines = correct_report.gradescope()["output"].splitlines()
    assert lines[0] == f"automatic 100 / 100; {written_text(written_max_score())}"
    assert [line.split()[0] for line in lines[1:11]] == list(POINTS)
    assert all(line.split()[1:] == [f"{p:g}", "/", f"{p:g}"] for line, p in zip(lines[1:11], POINTS.values()))
    assert "BONUS (not part of the 100): not attempted" in lines   # the reference .py has no bonus
