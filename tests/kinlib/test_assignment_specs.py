"""The stubs and the reference solutions of the assignment functions share one specification."""
import inspect

import numpy as np
import pytest

import kinlib
from autograder import reference
from kinlib import assignment
from kinlib.assignment._not_written import NOTEBOOKS

NAMES = assignment.FUNCTION_NAMES
ARGS = {  # smallest valid arguments of a stub (a function not here: its first case's arguments)
    "euler_angles_to_transform": ([0, 0, 0],),
    "forward_kinematics": ([kinlib.Bone()],),
    "transformed_tips": ([kinlib.Bone()], [0]),
    "catmull_rom_interpolation": ([(0.0, [0, 0, 0])], 0.0),
    "linear_blend_skinning": (np.zeros((1, 3)), [kinlib.Bone()], np.eye(4)[None], np.ones((1, 1))),
    "copy_skeleton_at": ([kinlib.Bone()], np.zeros(3)),
    "end_effectors_objective_and_gradient": ([kinlib.Bone()], [0], np.zeros(3)),
    "kinematics_jacobian": ([kinlib.Bone()], [0]),
    "line_search": (lambda z: 0.0, lambda z: z, np.zeros(1), np.zeros(1), 1.0),
    "projected_gradient_descent": (lambda z: 0.0, lambda z: z, lambda z: z, 1, np.zeros(1)),
}


def smallest_arguments(name):
    """``ARGS[name]``, or the arguments of ``name``'s first grading case."""
    if name in ARGS:
        return ARGS[name]
    from autograder.grader.cases import cases_for
    return cases_for(name)[0].args


def test_the_stubs_references_and_notebooks_are_of_the_same_functions():
    assert len(NAMES) == len(set(NAMES)) == len(NOTEBOOKS)
    assert set(NAMES) == set(reference.__all__) == set(NOTEBOOKS) >= set(ARGS)


@pytest.mark.parametrize("name", NAMES)
def test_reference_has_the_stubs_signature_and_docstring(name):
    stub, solution = getattr(assignment, name), getattr(reference, name)
    assert inspect.signature(stub) == inspect.signature(solution)
    assert solution.__doc__ == stub.__doc__
    for section in ("Parameters", "Returns"):
        assert section in stub.__doc__


@pytest.mark.parametrize("name", NAMES)
def test_stub_raises_not_implemented_naming_its_notebook(name):
    with pytest.raises(NotImplementedError, match=NOTEBOOKS[name]):
        getattr(assignment, name)(*smallest_arguments(name))


@pytest.mark.parametrize("name", NAMES)
def test_reference_runs_on_the_smallest_arguments(name):
    getattr(reference, name)(*smallest_arguments(name))


def test_kinlib_does_not_import_the_reference():
    import subprocess
    import sys
    code = "import sys, kinlib, kinlib.assignment; print(any(m.startswith('autograder') for m in sys.modules))"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True).stdout.strip() == "False"
