"""The visible checks students run are the grader's visible cases, up to date."""
import json

import numpy as np
import pytest

from autograder import reference
from autograder.distribute import visible
from kinlib import checks, workbook
from kinlib.assignment import FUNCTION_NAMES
from submissions import build


@pytest.fixture(autouse=True)
def clean():
    workbook.forget()
    yield
    workbook.forget()


def test_visible_cases_file_is_what_the_reference_gives_now():
    assert visible.main(["check"]) == 0


def test_every_function_has_visible_cases_and_none_come_from_the_course_rigs():
    cases = json.loads(checks.CASES_FILE.read_text())
    assert set(cases) == set(FUNCTION_NAMES)
    assert all(len(cases[name]) >= 2 for name in FUNCTION_NAMES)
    assert not any("course" in case["id"] for name in cases for case in cases[name])


def test_reference_passes_every_visible_check():
    workbook.use(reference)
    for name in FUNCTION_NAMES:
        assert checks.check(name, verbose=False) == len(json.loads(checks.CASES_FILE.read_text())[name])


def test_a_check_of_an_unwritten_function_says_so_in_one_line_and_returns(capsys):
    """Issue 27, spot 1: it raised NotImplementedError, and Run All stopped above the demos."""
    assert checks.check("linear_blend_skinning") == 0
    assert capsys.readouterr().out == ("linear_blend_skinning is not written yet: write it in the "
                                       "cell above, then run this cell again\n")


def test_a_check_of_a_released_blank_answer_says_so_in_one_line(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("KINLIB_ANSWERS", str(tmp_path / "answers"))
    cell = tmp_path / "cell.py"     # where its source can be read, as IPython keeps a cell's
    cell.write_text("@student\ndef catmull_rom_interpolation(keyframes, t):\n"
                    '    """The spec."""\n    # YOUR CODE HERE\n    raise NotImplementedError()\n')
    exec(compile(cell.read_text(), str(cell), "exec"), {"student": workbook.student})
    assert not workbook.written("catmull_rom_interpolation")
    assert checks.check("catmull_rom_interpolation") == 0
    assert capsys.readouterr().out == checks.not_written_line("catmull_rom_interpolation") + "\n"


def test_a_function_raising_not_implemented_after_a_case_passed_fails_that_case(capsys):
    calls = []

    def euler_angles_to_transform(xzx):
        calls.append(xzx)
        if len(calls) > 1:
            raise NotImplementedError("only the zero case so far")
        return reference.euler_angles_to_transform(xzx)

    workbook.use({"euler_angles_to_transform": euler_angles_to_transform})
    with pytest.raises(AssertionError, match="euler_angles_to_transform fails"):
        checks.check("euler_angles_to_transform")
    assert "raised NotImplementedError: only the zero case so far" in capsys.readouterr().out


@pytest.mark.parametrize("mutant", ["euler_order_reversed", "cr_tangents_not_scaled_by_h",
                                    "lbs_skips_column_zero", "ls_less_or_equal", "copy_shares_A"])
def test_visible_checks_catch_common_bugs(mutant, capsys):
    namespace = {}
    exec(build.submission_text(build.HERE / "mutants" / f"{mutant}.py"), namespace)
    workbook.use(reference)
    target = build.target(build.HERE / "mutants" / f"{mutant}.py")
    workbook.use({target: namespace[target]})
    with pytest.raises(AssertionError, match=target):
        checks.check(target)
    assert "✗" in capsys.readouterr().out


def test_the_currency_check_allows_last_bits_and_finds_a_real_change():
    import copy
    import json

    from autograder.distribute import visible
    committed = json.loads(visible.VISIBLE_FILE.read_text())
    assert visible.differences(committed, committed) == []
    last_bits, changed = copy.deepcopy(committed), copy.deepcopy(committed)
    case = next(c for c in committed["forward_kinematics"] if c["tolerance"] > 0)
    index = committed["forward_kinematics"].index(case)

    def nudge(value, by):   # the first number of the expected answer, moved by ``by``
        if isinstance(value, list):
            return [nudge(value[0], by)] + value[1:]
        if isinstance(value, dict):
            key = next(iter(value))
            return {**value, key: nudge(value[key], by)}
        return value + by
    last_bits["forward_kinematics"][index]["expected"] = nudge(case["expected"], 1e-15)
    changed["forward_kinematics"][index]["expected"] = nudge(case["expected"], 1e-6)
    assert visible.differences(committed, last_bits) == []
    assert visible.differences(committed, changed) == [
        f"forward_kinematics/{case['id']}: differs beyond {max(0.01 * case['tolerance'], 1e-12):.3g}"]


def test_check_reports_cpu_time_against_the_grader_budget(capsys):
    from autograder.grader.budgets import FACTOR, FLOOR
    workbook.use(reference)
    checks.check("projected_gradient_descent")
    out = capsys.readouterr().out
    assert f"budget per case is {FLOOR:g} s + {FACTOR:g} x the reference's time" in out
    assert "WARNING" not in out


def test_check_warns_a_function_within_3x_of_the_budget(capsys):
    import time
    from autograder.grader.budgets import FLOOR

    def projected_gradient_descent(f, grad_f, proj_z, max_iters, z):
        started = time.process_time()
        while time.process_time() - started < FLOOR / checks.WARN_WITHIN * 1.2:   # CPU work
            pass
        return reference.projected_gradient_descent(f, grad_f, proj_z, max_iters, z)

    workbook.use(reference)
    workbook.use({"projected_gradient_descent": projected_gradient_descent})
    checks.check("projected_gradient_descent")   # still passes: a warning, not a failure
    assert f"WARNING: within 3x of the {FLOOR:g} s budget" in capsys.readouterr().out
