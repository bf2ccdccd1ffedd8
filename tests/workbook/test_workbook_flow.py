"""Functions a student writes flow into every later step (kinlib.workbook)."""
import numpy as np
import pytest

import kinlib
from autograder import reference
from kinlib import workbook


@pytest.fixture(autouse=True)
def clean(tmp_path, monkeypatch):
    monkeypatch.setenv("KINLIB_ANSWERS", str(tmp_path / "answers"))
    workbook.forget()
    yield
    workbook.forget()


def test_unwritten_function_is_the_stub_naming_its_notebook():
    assert not workbook.written("forward_kinematics")
    value, message = workbook.try_call("forward_kinematics", [kinlib.Bone()])
    assert value is None and "03-forward-kinematics.ipynb" in message


def test_student_function_is_used_and_its_source_saved(tmp_path):
    @workbook.student
    def euler_angles_to_transform(xzx):
        return np.eye(4) * 2

    assert workbook.solution("euler_angles_to_transform") is euler_angles_to_transform
    saved = (tmp_path / "answers" / "euler_angles_to_transform.py").read_text()
    assert "def euler_angles_to_transform(xzx):" in saved and "@" not in saved
    assert "import numpy as np" in saved  # what it uses from the notebook comes along


def test_saved_answers_load_in_a_later_notebook_and_call_each_other(tmp_path):
    folder = tmp_path / "answers"
    folder.mkdir()
    (folder / "forward_kinematics.py").write_text(
        "def forward_kinematics(skeleton):\n    return np.stack([np.eye(4)] * len(skeleton))\n")
    (folder / "transformed_tips.py").write_text(
        "def transformed_tips(skeleton, b):\n"
        "    T = forward_kinematics(skeleton)\n"
        "    return np.concatenate([(T[i] @ skeleton[i].rest_T @ [skeleton[i].length, 0, 0, 1])[:3] for i in b])\n")
    namespace = {}
    assert workbook.load_answers(namespace) == ["forward_kinematics", "transformed_tips"]
    tips = namespace["transformed_tips"]([kinlib.Bone(length=2.0)], [0])
    assert np.allclose(tips, [2, 0, 0])


def test_a_broken_saved_answer_is_reported_and_skipped(tmp_path, capsys):
    folder = tmp_path / "answers"
    folder.mkdir()
    (folder / "line_search.py").write_text("def line_search(:\n")
    assert workbook.load_answers() == []
    assert "could not load your line_search" in capsys.readouterr().out


def test_lecturers_plug_in_the_reference():
    workbook.use(reference)
    assert all(workbook.written(name) for name in kinlib.assignment.FUNCTION_NAMES)
    value, message = workbook.try_call("euler_angles_to_transform", [0, 90, 0])
    assert message is None and np.allclose(value[:3, 0], [0, 1, 0])


def test_a_failing_student_function_gives_a_message_not_a_crash():
    @workbook.student
    def linear_blend_skinning(V, skeleton, T, W):
        raise ValueError("shapes do not match")

    value, message = workbook.try_call("linear_blend_skinning", None, None, None, None)
    assert value is None and "ValueError: shapes do not match" in message


def test_only_assignment_names_are_accepted():
    with pytest.raises(ValueError, match="not one of the assignment functions"):
        @workbook.student
        def my_helper():
            pass


def test_a_released_answer_cell_raising_bare_not_implemented_names_the_notebook():
    @workbook.student
    def catmull_rom_interpolation(keyframes, t):
        raise NotImplementedError()

    value, message = workbook.try_call("catmull_rom_interpolation", [], 0.0)
    assert value is None and "04-keyframes.ipynb" in message


def test_saved_answer_carries_its_helpers_modules_and_constants(tmp_path):
    import math
    namespace = {"__name__": "__main__"}
    helpers = tmp_path / "helpers.py"   # a notebook keeps each cell's source like this
    helpers.write_text("import numpy as np\nimport math\nSTEP = 1e-7\n"
                       "def rotation_about_x(degrees):\n"
                       "    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))\n"
                       "    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])\n")
    exec(compile(helpers.read_text(), str(helpers), "exec"), namespace)
    source = (
        "def euler_angles_to_transform(xzx):\n"
        "    T = np.eye(4)\n"
        "    T[:3, :3] = rotation_about_x(xzx[2] + 0 * STEP)\n"
        "    return T\n")
    path = tmp_path / "cell.py"
    path.write_text(source)
    exec(compile(source, str(path), "exec"), namespace)
    workbook.student(namespace["euler_angles_to_transform"])
    saved = (tmp_path / "answers" / "euler_angles_to_transform.py").read_text()
    assert "import numpy as np" in saved and "STEP = 1e-07" in saved and "def rotation_about_x" in saved
    workbook.forget()
    loaded = {}
    workbook.load_answers(loaded)
    assert np.allclose(loaded["euler_angles_to_transform"]([0, 0, 90])[:3, :3],
                       [[1, 0, 0], [0, 0, -1], [0, 1, 0]])
    assert math.isclose(loaded["euler_angles_to_transform"]([0, 0, 90])[0, 0], 1.0)


def test_while_nbgrader_autogrades_demos_and_visible_checks_never_call_the_students_code(
        monkeypatch, capsys):
    """A slow or hanging demo would time out the whole notebook in nbgrader and
    drop the student's grade: during autograding only the hidden test cells
    (with their CPU budgets) call the student's functions."""
    from kinlib import checks, ik_scene_report
    from kinlib.views import rig_demo

    calls = []

    def spy(name):
        def function(*args):
            calls.append(name)
            return getattr(reference, name)(*args)
        function.__name__ = name
        return function

    workbook.use({name: spy(name) for name in kinlib.assignment.FUNCTION_NAMES})
    rig = kinlib.bundled_rig("desk-lamp")

    monkeypatch.setenv("NBGRADER_EXECUTION", "autograde")
    value, message = workbook.try_call("forward_kinematics", rig.skeleton)
    assert value is None and "nbgrader autogrades" in message
    assert checks.check("forward_kinematics") == 0
    assert ik_scene_report(iterations=5, rigs=["desk-lamp"]) == []
    rig_demo(rig)
    assert calls == []
    assert capsys.readouterr().out.count("not run while nbgrader autogrades") == 2

    monkeypatch.setenv("NBGRADER_EXECUTION", "validate")   # nbgrader's validate runs everything
    assert checks.check("forward_kinematics", verbose=False) > 0
    assert ik_scene_report(iterations=5, rigs=["desk-lamp"])[0]["energy"] >= 0
    assert "forward_kinematics" in calls and "projected_gradient_descent" in calls
    calls.clear()
    rig_demo(rig)
    assert "forward_kinematics" in calls   # so the view above was kept from calling it


def _run_cell(tmp_path, source, name="cell.py") -> dict:
    """Run ``source`` as a notebook cell would be: from a file, so its source can be read."""
    cell = tmp_path / name
    cell.write_text(source)
    namespace = {"student": workbook.student, "np": np}
    exec(compile(source, str(cell), "exec"), namespace)
    return namespace


BLANK_FK = ("@student\ndef forward_kinematics(skeleton):\n    \"\"\"The spec.\"\"\"\n"
            "    # YOUR CODE HERE\n    raise NotImplementedError()\n")


def test_a_released_blank_answer_cell_writes_nothing_and_saves_nothing(tmp_path):
    namespace = _run_cell(tmp_path, BLANK_FK)
    assert not workbook.written("forward_kinematics")
    assert workbook.solution("forward_kinematics") is kinlib.assignment.forward_kinematics   # the stub
    assert not (tmp_path / "answers" / "forward_kinematics.py").exists()
    with pytest.raises(NotImplementedError):            # the cell's own function is unchanged
        namespace["forward_kinematics"]([kinlib.Bone()])


def test_a_blank_answer_cell_takes_back_what_load_answers_brought(tmp_path):
    folder = tmp_path / "answers"
    folder.mkdir()
    (folder / "forward_kinematics.py").write_text(
        "def forward_kinematics(skeleton):\n    return np.stack([np.eye(4)] * len(skeleton))\n")
    assert workbook.load_answers() == ["forward_kinematics"]
    _run_cell(tmp_path, BLANK_FK)                        # the notebook is the answer, and it is blank
    assert not workbook.written("forward_kinematics")
    assert (folder / "forward_kinematics.py").is_file()  # nothing the student wrote is deleted


def test_a_saved_blank_answer_is_not_loaded(tmp_path):
    folder = tmp_path / "answers"
    folder.mkdir()
    (folder / "forward_kinematics.py").write_text(BLANK_FK.replace("@student\n", ""))
    assert workbook.load_answers() == [] and not workbook.written("forward_kinematics")


def test_an_answer_with_code_before_its_raise_is_written(tmp_path):
    _run_cell(tmp_path, BLANK_FK.replace("    # YOUR CODE HERE\n", "    T = np.eye(4)\n"))
    assert workbook.written("forward_kinematics")


def test_ready_says_in_one_line_per_function_where_to_write_it(capsys):
    assert not workbook.ready("forward_kinematics", "line_search", "forward_kinematics")
    assert capsys.readouterr().out.splitlines() == [
        "this cell needs forward_kinematics, which is not written yet: fill it in in "
        "notebooks/03-forward-kinematics.ipynb, then run this cell again",
        "this cell needs line_search, which is not written yet: fill it in in "
        "notebooks/07-ik-solver.ipynb, then run this cell again"]
    workbook.use(reference)
    assert workbook.ready("forward_kinematics", "line_search") and capsys.readouterr().out == ""
    workbook.forget("gauss_newton_step")
    assert workbook.missing("forward_kinematics", "gauss_newton_step") == ["gauss_newton_step"]
    with pytest.raises(ValueError, match="'helper' is not one of the assignment functions"):
        workbook.ready("helper")


def test_while_nbgrader_autogrades_ready_is_false_and_says_why(monkeypatch, capsys):
    workbook.use(reference)
    monkeypatch.setenv("NBGRADER_EXECUTION", "autograde")
    assert not workbook.ready("forward_kinematics")
    assert "not run while nbgrader autogrades" in capsys.readouterr().out
    assert workbook.missing("forward_kinematics") == ["forward_kinematics"]
