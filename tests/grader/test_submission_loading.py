"""What the grader takes from a notebook, and what wins (autograder/grader/submission.py)."""
import json

import nbformat
import pytest

from autograder.grader.grade import grade_submission
from autograder.grader.submission import SubmissionError, read_submission
from autograder.distribute.workbook_cells import answer_id
from autograder.grader.reference_source import solution_source

EULER = solution_source("euler_angles_to_transform")
STUB = '''@student
def euler_angles_to_transform(xzx):
    """The spec."""
    # YOUR CODE HERE
    raise NotImplementedError()
'''


def _answer(source: str, name: str = "euler_angles_to_transform"):
    cell = nbformat.v4.new_code_cell(source)
    cell.metadata["nbgrader"] = {"solution": True, "grade": False, "locked": False,
                                 "grade_id": answer_id(name), "schema_version": 3}
    return cell


def _write(path, *cells):
    notebook = nbformat.v4.new_notebook(cells=list(cells))
    nbformat.write(notebook, path)
    return path


def _defined(source, name: str) -> list[str]:
    """Where the statements defining ``name`` come from."""
    return [s.where for s in source.statements if name in s.defines]


def test_demo_cells_and_the_answers_prints_and_loops_are_left_out(tmp_path):
    path = _write(tmp_path / "02.ipynb",
                  nbformat.v4.new_code_cell("import numpy as np\nfrom kinlib.workbook import student\n"
                                            "arm = bundled_rig('robot-arm')\nTOL = 1e-9"),
                  _answer(EULER + "\nprint(euler_angles_to_transform(arm.skeleton[0].xzx))\n"
                          "for k in range(3):\n    print(k)"),
                  nbformat.v4.new_code_cell("b = arm.ik_constraints\nrig_demo(arm)"))
    source = read_submission(path)
    assert "print(" not in source.text and "rig_demo" not in source.text and "arm" not in source.text
    assert "TOL = 1e-9" in source.text and "import numpy as np" in source.text
    report = grade_submission(path, functions=["euler_angles_to_transform"])
    assert report.score == report.max_score == 8 and report.problems == {}


def test_constants_of_a_students_own_cell_are_kept_but_nothing_that_reads_a_rig(tmp_path):
    own = nbformat.v4.new_code_cell("import numpy as np\nDEG = np.pi / 180\nI3 = np.eye(3)\nHALF = DEG / 2\n"
                                    "lamp = bundled_rig('desk-lamp')\nb = lamp.ik_constraints\n"
                                    "table = [k for k in range(3)]")
    source = read_submission(_write(tmp_path / "own.ipynb", own))
    assert [s.defines for s in source.statements] == [["np"], ["DEG"], ["I3"], ["HALF"]]


def test_a_failing_answer_costs_its_own_function_and_is_named_once(tmp_path):
    broken = EULER.replace("def euler_angles_to_transform", "@undefined_decorator\ndef euler_angles_to_transform")
    path = _write(tmp_path / "02.ipynb", _answer(broken),
                  _answer(solution_source("catmull_rom_interpolation"), "catmull_rom_interpolation"))
    report = grade_submission(path, functions=["euler_angles_to_transform", "catmull_rom_interpolation"])
    scores = report.by_function()
    assert scores["euler_angles_to_transform"][0] == 0
    assert scores["catmull_rom_interpolation"][0] == scores["catmull_rom_interpolation"][1] == 12
    problem = report.problems["euler_angles_to_transform"]
    assert "02.ipynb, cell 0 (answer-euler_angles_to_transform)" in problem and "undefined_decorator" in problem
    euler_cases = [c for c in report.cases if c.function == "euler_angles_to_transform"]
    assert all("Traceback" not in c.feedback and len(c.feedback.splitlines()) <= 2 for c in euler_cases)


def test_the_untouched_stub_is_not_written_yet_and_costs_no_child(tmp_path):
    path = _write(tmp_path / "02.ipynb", _answer(STUB))
    source = read_submission(path)
    assert source.not_written == {"euler_angles_to_transform": "02.ipynb, cell 0 (answer-euler_angles_to_transform)"}
    report = grade_submission(path, functions=["euler_angles_to_transform"])
    assert report.score == 0
    assert report.problems["euler_angles_to_transform"].startswith("euler_angles_to_transform is not written yet")


def test_the_notebook_wins_over_my_answers_which_fills_in_what_is_missing(tmp_path):
    folder = tmp_path / "notebooks"
    (folder / "my-answers").mkdir(parents=True)
    (folder / "my-answers" / "euler_angles_to_transform.py").write_text("def euler_angles_to_transform(xzx):\n    return 'old'\n")
    (folder / "my-answers" / "forward_kinematics.py").write_text(solution_source("forward_kinematics"))
    _write(folder / "02.ipynb", _answer(EULER))
    _write(folder / "03.ipynb", _answer(STUB.replace("euler_angles_to_transform", "forward_kinematics"),
                                        "forward_kinematics"))
    source = read_submission(folder)
    assert source.origin["euler_angles_to_transform"] == "02.ipynb, cell 0 (answer-euler_angles_to_transform)"
    assert source.origin["forward_kinematics"] == "my-answers/forward_kinematics.py"
    assert "return 'old'" not in source.text
    assert source.not_written == {}
    # the fallback's statements come first, so a notebook's helper of the same name wins
    assert source.statements[0].where.startswith("my-answers/")


def test_a_definition_outside_answer_cells_counts_only_when_nothing_else_defines_it(tmp_path):
    scratch = nbformat.v4.new_code_cell("def euler_angles_to_transform(xzx):\n    return 'scratch'\n")
    with_answer = read_submission(_write(tmp_path / "a.ipynb", _answer(EULER), scratch))
    assert "'scratch'" not in with_answer.text
    alone = read_submission(_write(tmp_path / "b.ipynb", scratch))   # a notebook without answer cells
    assert _defined(alone, "euler_angles_to_transform") == ["b.ipynb, cell 0"]


def test_checkpoints_and_hidden_folders_are_not_read(tmp_path):
    folder = tmp_path / "notebooks"
    (folder / ".ipynb_checkpoints").mkdir(parents=True)
    _write(folder / ".ipynb_checkpoints" / "02-checkpoint.ipynb", _answer(STUB))
    _write(folder / "02.ipynb", _answer(EULER))
    source = read_submission(folder)
    assert source.files == [str(folder / "02.ipynb")] and source.not_written == {}


@pytest.mark.parametrize("content, said", [
    ("[" * 100_000, "not a readable notebook"),
    (json.dumps({"cells": 5}), "no list of cells"),
    (json.dumps({"cells": [{"cell_type": "code", "source": [1, 2], "metadata": {}}]}), "not text"),
    (json.dumps({"cells": [{"cell_type": "code", "source": "-" * 200_000 + "1", "metadata": {}}]}),
     "longer than"),
    (json.dumps({"cells": [{"cell_type": "code", "source": "-" * 20_000 + "1", "metadata": {}}]}),
     "cannot be parsed"),   # MemoryError in ast.parse
    (json.dumps({"cells": [{"cell_type": "code", "source": "a" + ".b" * 60_000, "metadata": {}}]}),
     "cannot be parsed"),   # RecursionError
    ("\xff\xfe", "not a readable notebook"),
])
def test_a_broken_notebook_in_a_folder_is_a_warning_and_the_rest_is_read(tmp_path, content, said):
    folder = tmp_path / "notebooks"
    folder.mkdir()
    (folder / "01-broken.ipynb").write_text(content, encoding="latin-1")
    _write(folder / "02.ipynb", _answer(EULER))
    source = read_submission(folder)
    assert any(said in warning and "01-broken.ipynb" in warning for warning in source.warnings), source.warnings
    assert source.origin["euler_angles_to_transform"].startswith("02.ipynb")


def test_a_single_unreadable_file_or_an_empty_folder_is_a_submission_error(tmp_path):
    (tmp_path / "x.ipynb").write_text("{")
    with pytest.raises(SubmissionError, match="x.ipynb"):
        read_submission(tmp_path / "x.ipynb")
    (tmp_path / "empty").mkdir()
    with pytest.raises(SubmissionError, match="no .py or .ipynb"):
        read_submission(tmp_path / "empty")


def test_an_answer_that_only_re_exports_a_kinlib_helper_is_refused(tmp_path):
    path = tmp_path / "reexport.py"
    path.write_text("from kinlib.views.posing import tips_from_transforms as transformed_tips\n"
                    "from kinlib.assignment import forward_kinematics\n")
    report = grade_submission(path, functions=["transformed_tips", "forward_kinematics"])
    assert report.score == 0
    assert "is kinlib's own kinlib.views.posing.tips_from_transforms, not an answer" in \
        report.problems["transformed_tips"]
    assert "forward_kinematics" not in report.problems   # the stub runs, and says where to write it
    assert all("NotImplementedError" in c.feedback for c in report.cases if c.function == "forward_kinematics")
