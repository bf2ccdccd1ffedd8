"""The bonus functions of notebook 08 (gauss_newton_step, levenberg_marquardt_step):
graded by the same grader as the assignment functions, but counted apart from their 100 points."""
import ast
import csv
import inspect
import json

import nbformat
import pytest
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

from autograder import reference
from autograder.distribute import visible
from autograder.grader import cli
from autograder.grader.cases import BONUS_POINTS, POINTS, cases_for
from autograder.grader.grade import grade_submission
from autograder.grader.nbgrader_checks import points
from autograder.grader.reference_source import solution_source
from conftest import REPO
from kinlib import assignment, checks, workbook
from kinlib.assignment import BONUS_FUNCTION_NAMES, FUNCTION_NAMES
from kinlib.assignment._not_written import BONUS_NOTEBOOKS

CORPUS = REPO / "tests" / "submissions" / "bonus"
MUTANTS = sorted((CORPUS / "mutants").glob("*.py"))
ALTERNATIVES = sorted((CORPUS / "alternatives").glob("*.py"))
NOTEBOOK = REPO / "notebooks" / "bonus" / "08-beyond-gradient-descent.ipynb"
SMALLEST = {"gauss_newton_step": ([[1.0]], [2.0]), "levenberg_marquardt_step": ([[1.0]], [2.0], 1.0)}


def _target(path) -> str:
    docstring = ast.get_docstring(ast.parse(path.read_text()))
    return docstring.split(".")[0].removeprefix("target:").strip()


def _submission(tmp_path, snippet=None):
    """base.py, patched by a mutant (FIND/REPLACE) or followed by an alternative."""
    text = (CORPUS / "base.py").read_text()
    if snippet is not None and snippet.parent.name == "mutants":
        values = {node.targets[0].id: ast.literal_eval(node.value)
                  for node in ast.parse(snippet.read_text()).body if isinstance(node, ast.Assign)}
        assert text.count(values["FIND"]) == 1, snippet.name
        text = text.replace(values["FIND"], values["REPLACE"])
    elif snippet is not None:
        text += "\n\n" + snippet.read_text()
    path = tmp_path / ("base.py" if snippet is None else snippet.name)
    path.write_text(text)
    return path


@pytest.fixture
def fresh_workbook():
    workbook.forget()
    yield
    workbook.forget()


def test_bonus_points_are_counted_apart_from_the_hundred():
    assert sum(POINTS.values()) == 100 and set(POINTS) == set(FUNCTION_NAMES)
    assert BONUS_POINTS == {"gauss_newton_step": 4, "levenberg_marquardt_step": 6}
    for name in BONUS_FUNCTION_NAMES:
        cases = cases_for(name)
        assert abs(sum(c.points for c in cases) - BONUS_POINTS[name]) < 1e-9
        assert any(c.visible for c in cases) and any(not c.visible for c in cases)


@pytest.mark.parametrize("name", BONUS_FUNCTION_NAMES)
def test_bonus_stub_and_reference_share_the_spec_and_the_stub_names_notebook_08(name):
    stub, solution = getattr(assignment, name), getattr(reference, name)
    assert inspect.signature(stub) == inspect.signature(solution)
    assert solution.__doc__ == stub.__doc__ and "BONUS" in stub.__doc__
    with pytest.raises(NotImplementedError, match=BONUS_NOTEBOOKS[name]):
        stub(*SMALLEST[name])
    solution(*SMALLEST[name])


def test_bonus_references_name_the_bad_argument():
    with pytest.raises(ValueError, match="r must have shape"):
        reference.gauss_newton_step([[1.0, 0.0]], [1.0, 2.0])
    with pytest.raises(ValueError, match="J must be a 2-D"):
        reference.levenberg_marquardt_step([1.0], [1.0], 1.0)
    with pytest.raises(ValueError, match="damping"):
        reference.levenberg_marquardt_step([[1.0]], [1.0], 0.0)


def test_cli_grades_the_bonus_apart_in_the_table_csv_and_results_json(tmp_path, capsys):
    # base.py has only the two bonus functions: 0 of the 100, all of the bonus
    assert cli.main(["grade", str(_submission(tmp_path)), "--out", str(tmp_path / "out")]) == 0
    table = capsys.readouterr().out
    assert "bonus" in table.splitlines()[0] and "not in the total" in table
    row = next(csv.DictReader(open(tmp_path / "out" / "grades.csv")))
    assert float(row["automatic_score"]) == 0 and float(row["automatic_max_score"]) == 100
    assert float(row["bonus"]) == sum(BONUS_POINTS.values())
    results = json.loads((tmp_path / "out" / "base" / "results.json").read_text())
    assert results["score"] == 0 and results["max_score"] == 100
    assert abs(sum(t["max_score"] for t in results["tests"]) - 100) < 1e-4   # no bonus test among them
    bonus = results["extra_data"]["bonus"]
    assert bonus["score"] == bonus["max_score"] == sum(BONUS_POINTS.values())
    assert {t["name"].split("/")[0] for t in bonus["tests"]} == set(BONUS_FUNCTION_NAMES)
    assert "BONUS (not part of the 100): 10 of 10 points" in results["output"]


@pytest.mark.parametrize("snippet", ALTERNATIVES, ids=[s.stem for s in ALTERNATIVES])
def test_correct_bonus_alternative_gets_full_bonus_marks(tmp_path, snippet):
    report = grade_submission(_submission(tmp_path, snippet), functions=(),
                              bonus=BONUS_FUNCTION_NAMES)
    assert [(c.id, c.feedback) for c in report.bonus_cases if not c.passed] == []
    assert report.bonus_score == sum(BONUS_POINTS.values()) and report.cases == []


@pytest.mark.parametrize("snippet", MUTANTS, ids=[s.stem for s in MUTANTS])
def test_bonus_mutant_loses_points_on_its_function_only(tmp_path, snippet):
    target = _target(snippet)
    report = grade_submission(_submission(tmp_path, snippet), functions=(),
                              bonus=BONUS_FUNCTION_NAMES)
    scores = report.bonus_by_function()
    assert scores[target][0] < BONUS_POINTS[target], f"{snippet.stem} got full marks"
    for other in set(BONUS_FUNCTION_NAMES) - {target}:
        assert scores[other] == (BONUS_POINTS[other], BONUS_POINTS[other])
    assert all(c.feedback for c in report.bonus_cases if not c.passed)


def test_nbgrader_cells_give_the_bonus_points_the_cli_gives(tmp_path):
    assert points("gauss_newton_step", reference.gauss_newton_step, show=False) == 4.0
    namespace = {}
    exec(_submission(tmp_path, CORPUS / "mutants" / "lm_marquardt_scaling.py").read_text(), namespace)
    mutant_points = points("levenberg_marquardt_step", namespace["levenberg_marquardt_step"], show=False)
    cli_points = grade_submission(tmp_path / "lm_marquardt_scaling.py", functions=(),
                                  bonus=["levenberg_marquardt_step"]).bonus_score
    assert mutant_points == cli_points < 6


def test_visible_bonus_cases_are_current_and_the_reference_passes_them(fresh_workbook):
    assert visible.main(["check"]) == 0
    cases = json.loads(checks.BONUS_CASES_FILE.read_text())
    assert set(cases) == set(BONUS_FUNCTION_NAMES)
    workbook.use(reference)
    for name in BONUS_FUNCTION_NAMES:
        assert checks.check(name, verbose=False) == len(cases[name]) >= 3


def test_bonus_notebook_is_graded_apart_from_the_ten():
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    graded = {c.metadata["nbgrader"]["grade_id"]: c.metadata["nbgrader"]["points"]
              for c in notebook.cells if c.metadata.get("nbgrader", {}).get("grade")}
    by_hand = {grade_id for grade_id in graded if grade_id.startswith("bonus-q-")}   # its written questions
    assert {k: v for k, v in graded.items() if k not in by_hand} == {
        f"bonus-{name}": points for name, points in BONUS_POINTS.items()}
    assert len(by_hand) == 2
    answers = {c.metadata["nbgrader"]["grade_id"] for c in notebook.cells
               if c.cell_type == "code" and c.metadata.get("nbgrader", {}).get("solution")}
    assert answers == {f"answer-{name}" for name in BONUS_FUNCTION_NAMES}


def test_bonus_notebook_runs_with_the_reference_answers(tmp_path, monkeypatch):
    notebook, error = _execute(NOTEBOOK, tmp_path, monkeypatch, _reference_answers(tmp_path / "answers"),
                               grader_cases=True)
    assert error is None, error
    outputs = [o for c in notebook.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert [o for o in outputs if o.output_type == "error"] == []
    printed = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    for method in ("gradient descent", "Gauss-Newton", "Levenberg-Marquardt"):
        assert printed.count(f" {method:20s} E = ") == 4, method     # one line per scene
    assert "is not ready" not in printed and "loaded 10 of your functions" in printed
    # the bonus test cells, given the grader's call as autograde gives it, gave full points
    results = [o["data"]["text/plain"] for o in outputs if o.output_type == "execute_result"]
    assert "4.0" in results and "6.0" in results


def _reference_answers(folder):
    folder.mkdir()
    for name in FUNCTION_NAMES:      # as @student would have saved them in notebooks 2 to 7
        (folder / f"{name}.py").write_text(solution_source(name))
    return folder


def _execute(path, tmp_path, monkeypatch, answers=None, folder=None, grader_cases=False):
    """Run the notebook at ``path`` in ``folder`` (default tmp_path); answers: $KINLIB_ANSWERS.

    ``grader_cases``: first give each test cell the grader's call, as the course's
    ``nbgrader autograde`` does (``nbgrader_test_cells.GraderCases``)."""
    if answers is None:
        monkeypatch.delenv("KINLIB_ANSWERS", raising=False)
    else:
        monkeypatch.setenv("KINLIB_ANSWERS", str(answers))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("MPLCONFIGDIR", str(tmp_path))
    notebook = nbformat.read(path, as_version=4)
    if grader_cases:
        from autograder.grader.nbgrader_test_cells import GraderCases
        for index, cell in enumerate(notebook.cells):
            GraderCases().preprocess_cell(cell, {}, index)
    client = NotebookClient(notebook, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(folder or tmp_path)}})
    try:
        client.execute()
    except CellExecutionError as error:
        return notebook, str(error)
    return notebook, None


def test_release_puts_the_bonus_notebook_in_notebooks_bonus_without_solutions(tmp_path, monkeypatch):
    from autograder.distribute.release import build_release, find_solutions

    bundle = build_release(tmp_path / "bundle")
    released = bundle / "notebooks" / "bonus" / NOTEBOOK.name
    assert released.is_file() and not (bundle / "notebooks" / NOTEBOOK.name).exists()
    assert find_solutions(bundle) == []
    cells = nbformat.read(released, as_version=4).cells
    answer_cells = [c for c in cells if c.cell_type == "code" and c.metadata.get("nbgrader", {}).get("solution")]
    assert len(answer_cells) == 2 and all("YOUR CODE HERE" in c.source for c in answer_cells)
    assert not any("points(" in c.source for c in cells)
    # the scan would find the bonus solution if it leaked
    assert any("solution lines" in leak for leak in find_solutions(REPO / "notebooks" / "bonus"))
    # A student's copy, run where it is, finds the answers of notebooks 2-7 in notebooks/my-answers
    # and runs to its end (issue 27): each bonus check says to write its function, the race
    # says where to write the steps, and races gradient descent alone.
    monkeypatch.setenv("PYTHONPATH", str(bundle))
    _reference_answers(bundle / "notebooks" / "my-answers")
    notebook, error = _execute(released, tmp_path, monkeypatch, folder=released.parent)
    assert error is None
    printed = "".join(o.get("text", "") for c in notebook.cells if c.cell_type == "code"
                      for o in c.get("outputs", []) if o.output_type == "stream")
    assert "loaded 10 of your functions from notebooks 2 to 7" in printed
    for name in BONUS_FUNCTION_NAMES:
        assert f"{name} is not written yet: write it in the cell above" in printed
        assert f"this cell needs {name}, which is not written yet: fill it in in notebooks/bonus/" in printed
    assert printed.count(" gradient descent     E = ") == 4 and " Gauss-Newton         E = " not in printed
