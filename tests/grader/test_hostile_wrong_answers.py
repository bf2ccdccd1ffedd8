"""Wrong answers: wrong values and types score 0, and mutating the inputs fails
where the spec says they stay untouched.

How the submissions are built and what is checked after each: hostile_submissions.py.
"""
from __future__ import annotations

import numpy as np
import pytest

from autograder import reference
from autograder.grader.cases import cases_for
from hostile_submissions import (  # noqa: F401 (fixtures are used by name)
    assert_full, assert_zero, calibrated, cases_of, grade, hostile, limits_only,
    nothing_leaks)


# ---- wrong values ----------------------------------------------------------------------

WRONG_RETURNS = {
    "nan": "np.full((4, 4), np.nan)",
    "infinity": "np.full((4, 4), np.inf)",
    "wrong shape": "np.eye(3)",
    "flat": "np.eye(4).ravel()",
    "string": "'np.eye(4)'",
    "none": "None",
    "generator": "(row for row in np.eye(4))",
    "custom object": "type('Matrix', (), {'__array__': lambda self, *a, **k: np.eye(4)})()",
    "dict": "{'T': np.eye(4)}",
    "bool array": "np.ones((4, 4), dtype=bool)",
    "complex": "np.eye(4) + 0j",
    "object array": "np.array([[object()] * 4] * 4)",
}


@pytest.mark.parametrize("kind", WRONG_RETURNS)
def test_wrong_values_and_types_score_0(tmp_path, kind):
    report = grade(tmp_path, hostile(f'''
        def euler_angles_to_transform(xzx):
            return {WRONG_RETURNS[kind]}
    '''), ["euler_angles_to_transform"])
    assert_zero(report, "euler_angles_to_transform")


def test_nested_lists_are_array_like_and_get_full_marks(tmp_path):
    """The grader accepts any array_like of the right shape and values."""
    report = grade(tmp_path, hostile('''
        _reference_euler = euler_angles_to_transform
        _reference_fk = forward_kinematics
        def euler_angles_to_transform(xzx):
            return tuple(tuple(row) for row in _reference_euler(xzx).tolist())
        def forward_kinematics(skeleton):
            return _reference_fk(skeleton).tolist()
    '''), ["euler_angles_to_transform", "forward_kinematics"])
    assert_full(report, "euler_angles_to_transform")
    assert_full(report, "forward_kinematics")


# ---- mutated inputs --------------------------------------------------------------------

def _skeleton_posed(skeleton) -> bool:
    return any(np.any(bone.xzx != 0) for bone in skeleton)


MUTATIONS = {
    # function: (hostile snippet, neighbour, does case (its args) see its input change?)
    "forward_kinematics": ('''
        _reference = forward_kinematics
        def forward_kinematics(skeleton):
            T = _reference(skeleton)
            for bone in skeleton:
                bone.xzx[:] = 0      # "reset the pose" after computing
            return T
    ''', "transformed_tips", lambda args: _skeleton_posed(args[0])),
    "copy_skeleton_at": ('''
        def copy_skeleton_at(skeleton, A):
            A = np.asarray(A, dtype=float).reshape(-1)
            if A.size != 3 * len(skeleton):
                raise ValueError("A has the wrong length")
            for i, bone in enumerate(skeleton):
                bone.xzx = A[3 * i:3 * i + 3].copy()    # poses the input, then copies it
            return [bone.copy() for bone in skeleton]
    ''', "euler_angles_to_transform", lambda args: len(args[1]) == 3 * len(args[0])),
    "line_search": ('''
        _reference = line_search
        def line_search(f, proj_z, z, dz, max_step):
            sigma = _reference(f, proj_z, z, dz, max_step)
            z += sigma * dz          # "takes the step" in place
            return sigma
    ''', "euler_angles_to_transform", lambda args: reference.line_search(*args) * np.any(args[3]) != 0),
    "projected_gradient_descent": ('''
        _reference = projected_gradient_descent
        def projected_gradient_descent(f, grad_f, proj_z, max_iters, z):
            result = _reference(f, grad_f, proj_z, max_iters, z)
            z[...] = result          # updates the start in place
            return result.copy()
    ''', "euler_angles_to_transform",
        lambda args: not np.array_equal(reference.projected_gradient_descent(*args), args[4])),
    "kinematics_jacobian": ('''
        _reference = kinematics_jacobian
        def kinematics_jacobian(skeleton, b):
            J = _reference(skeleton, b)
            skeleton[0].xzx[0] += H      # a perturbation never undone
            return J
    ''', "euler_angles_to_transform", lambda args: True),
}


@pytest.mark.parametrize("function", MUTATIONS)
def test_mutating_inputs_fails_where_the_spec_says_untouched(tmp_path, function):
    snippet, neighbour, changes = MUTATIONS[function]
    report = grade(tmp_path, hostile(snippet), [function, neighbour])
    assert_full(report, neighbour)
    expected = {case.id: not changes(case.args) for case in cases_for(function)}
    got = {case.id: case.passed for case in cases_of(report, function)}
    assert got == expected
    assert not all(expected.values())
    for case in cases_of(report, function):
        if not case.passed:
            assert "changed" in case.feedback, case.feedback


def test_sharing_arrays_with_the_input_fails_copy_skeleton_at(tmp_path):
    report = grade(tmp_path, hostile('''
        _reference = copy_skeleton_at
        def copy_skeleton_at(skeleton, A):
            copy = _reference(skeleton, A)
            for new, old in zip(copy, skeleton):
                new.rest_T = old.rest_T     # shared, not copied
            return copy
    '''), ["copy_skeleton_at"])
    failed = [c for c in cases_of(report, "copy_skeleton_at") if not c.passed]
    assert len(failed) == 3 and all("shares arrays" in c.feedback for c in failed)


def test_mutating_inputs_limits_only(tmp_path, limits_only):
    snippet, neighbour, _ = MUTATIONS["forward_kinematics"]
    report = grade(tmp_path, hostile(snippet), ["forward_kinematics", neighbour])
    assert_full(report, neighbour)
    assert 0 < report.by_function()["forward_kinematics"][0] < report.by_function()["forward_kinematics"][1]


