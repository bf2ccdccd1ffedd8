"""nbgrader's front end gives each function what the CLI gives it.

A real nbgrader course in tmp_path: a source notebook with an answer cell
and an autograded test cell per function (``autograder.nbgrader_tests``),
``nbgrader generate_assignment``, three submissions (correct; a bug in
forward_kinematics; a bug in line_search), ``nbgrader autograde``; then the
gradebook's per-cell scores are compared, function by function, with
``grade_submission`` on the same submitted notebooks.
"""
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import nbformat
import pytest

from autograder import nbgrader_tests
from autograder.cases import POINTS
from autograder.grade import grade_submission
from autograder.nbgrader_course import course_environment, run_nbgrader, scripts_path, write_course_config
from kinlib.assignment import FUNCTION_NAMES

COURSE = "kinematics"
ASSIGNMENT = "ps1"
BUGS = {  # student -> (function, what to replace, replacement)
    "alice": None,
    "bob": ("forward_kinematics", "\n                    @ rigid_inverse(bone.rest_T))", ")"),
    "carol": ("line_search", "< energy", "<= energy"),
}


def _run(command: list[str], root: Path, env: dict):
    return run_nbgrader(command, root, env, timeout=300)


def source_notebook():
    cells = [nbformat.v4.new_markdown_cell("# Problem set 1: the ten functions")]
    for name in FUNCTION_NAMES:
        cells.append(nbgrader_tests.solution_cell(name))
        cells.append(nbgrader_tests.test_cell(name))
    notebook = nbformat.v4.new_notebook(cells=cells)
    notebook.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                       "language": "python"}
    return notebook


def submission(release, bug):
    """The released notebook with the answers filled in (one bug if ``bug``)."""
    notebook = nbformat.from_dict(release)
    for cell in notebook.cells:
        grade_id = cell.metadata.get("nbgrader", {}).get("grade_id", "")
        if not grade_id.startswith("answer_"):
            continue
        name = grade_id[len("answer_"):]
        text = nbgrader_tests.solution_source(name)
        if bug and bug[0] == name:
            changed = text.replace(bug[1], bug[2])
            assert changed != text, f"the bug for {name} did not apply"
            text = changed
        cell.source = text
    return notebook


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    root = tmp_path_factory.mktemp("nbgrader-course")
    env = course_environment(root)
    write_course_config(root, COURSE)
    source = root / "source" / ASSIGNMENT
    source.mkdir(parents=True)
    nbformat.write(source_notebook(), source / f"{ASSIGNMENT}.ipynb")
    _run(["generate_assignment", ASSIGNMENT], root, env)
    release = nbformat.read(root / "release" / ASSIGNMENT / f"{ASSIGNMENT}.ipynb", as_version=4)
    for student, bug in BUGS.items():
        _submitted(root, student).parent.mkdir(parents=True)
        nbformat.write(submission(release, bug), _submitted(root, student))
    # The CLI grades the same submitted notebooks while nbgrader autogrades them.
    with ProcessPoolExecutor(max_workers=len(BUGS)) as pool:
        futures = {student: pool.submit(_cli_by_function, str(_submitted(root, student)))
                   for student in BUGS}
        _run(["autograde", ASSIGNMENT], root, env)
        # and on an autograded notebook, whose test cells hold the grader's call again
        autograded = pool.submit(_cli_by_function, str(root / "autograded" / "bob" / ASSIGNMENT
                                                       / f"{ASSIGNMENT}.ipynb"))
        cli = {student: future.result() for student, future in futures.items()}
        cli["bob-autograded"] = autograded.result()
    return root, cli


def _submitted(root: Path, student: str) -> Path:
    return root / "submitted" / student / ASSIGNMENT / f"{ASSIGNMENT}.ipynb"


def _cli_by_function(path: str):
    report = grade_submission(path)
    return report.by_function(), report.score


def test_release_hides_the_tests_and_the_solutions(course):
    course, _ = course
    release = (course / "release" / ASSIGNMENT / f"{ASSIGNMENT}.ipynb").read_text()
    assert "BEGIN SOLUTION" not in release and "rigid_inverse" not in release
    assert "nbgrader_tests" not in release and "HIDDEN TESTS" not in release
    notebook = nbformat.read(course / "release" / ASSIGNMENT / f"{ASSIGNMENT}.ipynb", as_version=4)
    points = {c.metadata["nbgrader"]["grade_id"]: c.metadata["nbgrader"]["points"]
              for c in notebook.cells if c.metadata.get("nbgrader", {}).get("grade")}
    assert points == {f"test_{name}": POINTS[name] for name in FUNCTION_NAMES}


def test_gradebook_scores_equal_the_cli_scores(course, monkeypatch):
    from nbgrader.api import Gradebook

    course, cli_results = course
    monkeypatch.setenv("PATH", scripts_path())

    db_url = "sqlite:///" + str(course / "gradebook.db")
    with Gradebook(db_url, course_id=COURSE) as gradebook:
        nbgrader_scores = {}
        for student in BUGS:
            notebook = gradebook.find_submission_notebook(ASSIGNMENT, ASSIGNMENT, student)
            nbgrader_scores[student] = {g.name: (g.score, g.max_score) for g in notebook.grades}
    for student, bug in BUGS.items():
        cli, cli_total = cli_results[student]
        got = {name: nbgrader_scores[student][f"test_{name}"] for name in FUNCTION_NAMES}
        assert got == {name: (cli[name][0], float(POINTS[name])) for name in FUNCTION_NAMES}, student
        for name in FUNCTION_NAMES:
            if bug and name == bug[0]:   # partial credit, not all or nothing
                assert 0 < got[name][0] < POINTS[name], (student, name, got[name])
            else:
                assert got[name][0] == POINTS[name], (student, name, got[name])
        assert sum(score for score, _ in got.values()) == pytest.approx(cli_total, abs=1e-9)
    assert cli_results["bob-autograded"] == cli_results["bob"]


def test_autograded_cells_show_the_case_table(course):
    course, _ = course
    notebook = nbformat.read(course / "autograded" / "bob" / ASSIGNMENT / f"{ASSIGNMENT}.ipynb",
                             as_version=4)
    cells = {c.metadata["nbgrader"]["grade_id"]: c for c in notebook.cells
             if c.metadata.get("nbgrader", {}).get("grade")}
    cell = cells["test_forward_kinematics"]
    assert "nbgrader_tests" in cell.source   # the hidden call was put back
    printed = "".join(o.get("text", "") for o in cell.outputs if o.output_type == "stream")
    assert "forward_kinematics:" in printed and "FAIL" in printed and "ok" in printed
    assert not any(o.output_type == "error" or o.get("name") == "stderr" for o in cell.outputs)
    result = [o for o in cell.outputs if o.output_type == "execute_result"]
    assert len(result) == 1 and 0 < float(result[0]["data"]["text/plain"]) < POINTS["forward_kinematics"]


# ---- the in-process runner on its own (no nbgrader) -----------------------------

def _namespace(bug=None) -> dict:
    namespace = {"__name__": "__main__"}
    for name in FUNCTION_NAMES:
        text = nbgrader_tests.solution_source(name)
        if bug and bug[0] == name:
            text = text.replace(bug[1], bug[2])
        exec(compile(text, f"<{name}>", "exec"), namespace)
    return namespace


def test_check_passes_the_reference_and_restores_the_globals(capsys):
    namespace = _namespace()
    before = dict(namespace)
    import kinlib.assignment as stubs
    stubs_before = {name: getattr(stubs, name) for name in FUNCTION_NAMES}
    assert nbgrader_tests.check("transformed_tips", namespace["transformed_tips"]) == (
        POINTS["transformed_tips"], POINTS["transformed_tips"])
    assert "transformed_tips: 8 / 8 points" in capsys.readouterr().out
    assert namespace == before
    assert {name: getattr(stubs, name) for name in FUNCTION_NAMES} == stubs_before


def test_check_raises_with_the_feedback_and_points_gives_partial_credit(capsys):
    namespace = _namespace(BUGS["carol"])
    with pytest.raises(AssertionError, match="line_search/projection-makes-it-flat"):
        nbgrader_tests.check("line_search", namespace["line_search"])
    score = nbgrader_tests.points("line_search", namespace["line_search"], show=False)
    assert 0 < score < POINTS["line_search"]
    assert capsys.readouterr().out.count("FAIL") == 1   # the table of check() only


@pytest.mark.filterwarnings("ignore:a warning")
def test_what_the_function_prints_stays_out_of_the_cell(capsys):
    def euler_angles_to_transform(xzx):
        print("debugging", xzx)
        print("to stderr", file=sys.stderr)
        import warnings
        warnings.warn("a warning")
        return namespace["euler_angles_to_transform"](xzx)

    namespace = _namespace()
    results = nbgrader_tests.run_cases("euler_angles_to_transform", euler_angles_to_transform)
    assert all(r.passed for r in results)
    assert "debugging" in results[0].output and "to stderr" in results[0].output
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""


def test_a_missing_function_and_a_hanging_one_cost_their_cases():
    results = nbgrader_tests.run_cases("line_search", None)
    assert results and not any(r.passed for r in results)
    assert "does not define line_search()" in results[0].feedback

    from autograder.budgets import Budget
    from autograder.cases import cases_for
    from autograder.runner import Limits

    def copy_skeleton_at(skeleton, A):
        while True:
            pass

    # a 0.2 s CPU budget per case (as if the reference took none), 0.3 s in all
    budgets = {case.id: Budget(0.0, 0.2) for case in cases_for("copy_skeleton_at")}
    results = nbgrader_tests.run_cases("copy_skeleton_at", copy_skeleton_at,
                                       limits=Limits(function_seconds=0.3), budgets=budgets)
    assert not any(r.passed for r in results)
    assert "used up its CPU budget" in results[0].feedback and "budget is 0.2 s" in results[0].feedback
    assert results[0].graded and results[0].cpu_seconds >= 0.2
    assert any(r.feedback.startswith("not run:") for r in results)


def test_test_cell_source_is_a_hidden_call_of_points():
    text = nbgrader_tests.test_cell_source("forward_kinematics")
    assert text.splitlines()[1:] == [
        "### BEGIN HIDDEN TESTS", "import importlib",
        'importlib.import_module("autograder.nbgrader_tests").points("forward_kinematics", '
        'forward_kinematics)',
        "### END HIDDEN TESTS"]
    assert "seed=7" in nbgrader_tests.test_cell_source("line_search", seed=7, hidden=False)
    with pytest.raises(ValueError):
        nbgrader_tests.test_cell_source("no_such_function")

