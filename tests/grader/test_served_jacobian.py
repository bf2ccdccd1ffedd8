"""The Jacobian the grader serves is the reference's, bit for bit (``reference/_served_jacobian.py``).

A submission whose function builds on ``kinematics_jacobian`` gets the
served one: it must be exactly the reference's numbers (and raise where the
reference raises), on every grading case's skeleton and on random ones:
shuffled bone orders, forests, a single bone, no effectors.
"""
import numpy as np
import pytest

from autograder import reference
from autograder.grader.cases import DEFAULT_SEED, cases_for
from autograder.reference._served_jacobian import kinematics_jacobian as served_jacobian
from kinlib.bone import Bone
from kinlib.random_skeleton import random_pose, random_skeleton


def _same_as_reference(skeleton, b):
    try:
        want = reference.kinematics_jacobian(skeleton, b)
    except Exception as error:  # noqa: BLE001 - then the served one raises the same
        with pytest.raises(type(error)) as raised:
            served_jacobian(skeleton, b)
        assert str(raised.value) == str(error)
        return
    got = served_jacobian(skeleton, b)
    assert (got.dtype, got.shape) == (want.dtype, want.shape)
    assert got.tobytes() == want.tobytes()


def test_served_jacobian_is_the_reference_on_every_grading_case():
    checked = 0
    for name in ("kinematics_jacobian", "end_effectors_objective_and_gradient"):
        for case in cases_for(name, DEFAULT_SEED):
            skeleton, b = case.args[0], case.args[1]
            _same_as_reference(skeleton, b)
            checked += 1
    assert checked > 0   # the cases have skeletons to check


@pytest.mark.parametrize("seed", range(12))
def test_served_jacobian_is_the_reference_on_random_skeletons(seed):
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng, int(rng.integers(1, 14)))
    for bone, pose in zip(skeleton, np.reshape(random_pose(rng, skeleton), (-1, 3))):
        bone.xzx = pose.copy()
    b = rng.choice(len(skeleton), size=int(rng.integers(0, len(skeleton) + 1)), replace=False)
    _same_as_reference(skeleton, b)


@pytest.mark.parametrize("skeleton, b", [
    ([Bone(parent_index=1), Bone(parent_index=0)], [0]),          # a cycle
    ([Bone(parent_index=5, length=1.0)], [0]),                       # a parent that is not a bone
    ([Bone(parent_index=-2, length=1.0), Bone(length=2.0)], [0, 1]),  # -2: the reference's own reading
    ([Bone(length=1.0)], [3]),                                       # an effector that is not a bone
])
def test_served_jacobian_fails_or_answers_as_the_reference_on_odd_skeletons(skeleton, b):
    _same_as_reference(skeleton, b)


def test_the_served_jacobian_is_what_the_grader_serves():
    served = reference.served_while_grading("end_effectors_objective_and_gradient")
    assert served["kinematics_jacobian"] is served_jacobian
    assert served["transformed_tips"] is reference.transformed_tips


def test_the_energies_handed_to_gradient_descent_are_the_references_bit_for_bit():
    """The PGD cases' (f, grad_f, proj_z) use the served Jacobian inside grad_f: the same bits."""
    from autograder.reference._served_jacobian import end_effectors_objective_and_gradient as served
    from kinlib.bundled_rigs import bundled_rig

    rng = np.random.default_rng(7)
    for name in ("desk-lamp", "hand"):
        rig = bundled_rig(name)
        b = rig.ik_constraints
        target = rng.normal(size=3 * len(b))
        want = reference.end_effectors_objective_and_gradient(rig.skeleton, b, target)
        got = served(rig.skeleton, b, target)
        for _ in range(3):
            A = rng.uniform(-60, 60, size=3 * len(rig.skeleton))
            assert got[0](A) == want[0](A)
            assert got[1](A).tobytes() == want[1](A).tobytes()
            assert got[2](A).tobytes() == want[2](A).tobytes()
