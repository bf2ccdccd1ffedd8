"""The fast paths of the solvers and benchmarks agree with the reference.

autograder/compiled_ik.py (CasADi-compiled IK problem) and
autograder/batched.py (FK over many poses, bone-major and sparse skinning)
must give the reference's numbers to rounding: 1e-12 on the rigs' scale.
Speed is measured in tests/benchmarks/, never asserted here.
"""
import numpy as np
import pytest

import kinlib
from autograder import reference as R
from autograder.batched import BoneMajorSkin, forward_kinematics_batched, linear_blend_skinning_sparse
from autograder.compiled_ik import CompiledIKProblem
from autograder.solvers import IKProblem, gauss_newton, levenberg_marquardt
from kinlib.random_skeleton import random_pose, random_skeleton

TOLERANCE = 1e-12


def random_problems(count=6, seed=7):
    """(skeleton, b, targets, angles): shuffled random forests and the bundled rigs."""
    rng = np.random.default_rng(seed)
    cases = []
    for _ in range(count):
        skeleton = random_skeleton(rng, int(rng.integers(1, 12)))
        b = rng.choice(len(skeleton), size=int(rng.integers(1, min(4, len(skeleton)) + 1)), replace=False)
        cases.append((skeleton, b, rng.standard_normal(3 * b.size), random_pose(rng, skeleton)))
    for name in ("desk-lamp", "hand"):
        rig = kinlib.bundled_rig(name)
        b = rig.ik_constraints
        cases.append((rig.skeleton, b, rng.standard_normal(3 * b.size) * 0.1, random_pose(rng, rig.skeleton)))
    return cases


@pytest.mark.parametrize("skeleton, b, targets, A", random_problems())
def test_compiled_problem_agrees_with_ik_problem(skeleton, b, targets, A):
    plain, compiled = IKProblem(skeleton, b, targets), CompiledIKProblem(skeleton, b, targets)
    assert np.abs(compiled.residual(A) - plain.residual(A)).max() <= TOLERANCE
    assert np.abs(compiled.jacobian(A) - plain.jacobian(A)).max() <= TOLERANCE
    assert abs(compiled.energy(A) - plain.energy(A)) <= TOLERANCE * max(1.0, plain.energy(A))
    assert np.abs(compiled.gradient(A) - plain.gradient(A)).max() <= TOLERANCE * max(
        1.0, np.abs(plain.gradient(A)).max())
    assert np.array_equal(compiled.project(A * 3), plain.project(A * 3))


def test_compiled_problem_remembers_no_stale_values():
    """Alternating angles (as a line search does) must not return the previous evaluation."""
    skeleton, b, targets, A = random_problems(1)[0]
    plain, compiled = IKProblem(skeleton, b, targets), CompiledIKProblem(skeleton, b, targets)
    for Z in (A, A + 1.0, A, A - 2.0):
        assert np.abs(compiled.residual(Z) - plain.residual(Z)).max() <= TOLERANCE
        assert np.abs(compiled.jacobian(Z) - plain.jacobian(Z)).max() <= TOLERANCE
    J = compiled.jacobian(A)
    J[:] = 0                                            # the caller's copy, not the cache
    assert np.abs(compiled.jacobian(A) - plain.jacobian(A)).max() <= TOLERANCE


def test_moved_targets_reuse_the_compiled_functions_and_change_the_residual():
    rig = kinlib.bundled_rig("hand")
    b = rig.ik_constraints
    A = random_pose(np.random.default_rng(3), rig.skeleton)
    first = CompiledIKProblem(rig.skeleton, b, np.zeros(3 * b.size))
    moved = first.moved_to(np.ones(3 * b.size))
    assert moved._tips_jacobian is not first._tips_jacobian         # own buffers ...
    assert np.abs(moved.residual(A) - IKProblem(rig.skeleton, b, np.ones(3 * b.size)).residual(A)).max() \
        <= TOLERANCE
    assert np.abs(first.residual(A) - moved.residual(A) - 1.0).max() <= TOLERANCE


def test_solvers_on_the_compiled_problem_take_the_plain_problems_steps():
    rig = kinlib.bundled_rig("desk-lamp")
    b = rig.ik_constraints
    targets = R.transformed_tips(R.copy_skeleton_at(rig.skeleton, random_pose(np.random.default_rng(0),
                                                                               rig.skeleton)), b)
    z0 = np.zeros(3 * len(rig.skeleton))
    for solver in (gauss_newton, levenberg_marquardt):
        plain = solver(IKProblem(rig.skeleton, b, targets), 5, z0)
        compiled = solver(CompiledIKProblem(rig.skeleton, b, targets), 5, z0)
        assert np.abs(compiled.angles - plain.angles).max() <= 1e-8, solver.__name__
        assert np.allclose(compiled.energies, plain.energies, rtol=1e-8, atol=1e-14), solver.__name__


def test_compiled_problem_names_a_wrong_argument():
    skeleton, b, targets, A = random_problems(1)[0]
    with pytest.raises(ValueError, match="targets"):
        CompiledIKProblem(skeleton, b, np.zeros(3 * len(b) + 1))
    with pytest.raises(ValueError, match="A must"):
        CompiledIKProblem(skeleton, b, targets).residual(np.zeros(3 * len(skeleton) + 3))


@pytest.mark.parametrize("seed", range(4))
def test_batched_forward_kinematics_agrees_with_the_reference(seed):
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng, 9)                  # shuffled: parents may follow children
    A = np.array([random_pose(rng, skeleton) for _ in range(5)])
    expected = np.array([R.forward_kinematics(R.copy_skeleton_at(skeleton, a)) for a in A])
    assert np.abs(forward_kinematics_batched(skeleton, A) - expected).max() <= TOLERANCE


@pytest.mark.parametrize("seed", range(4))
def test_bone_major_skin_agrees_with_the_reference(seed):
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng, 7)                  # some bones have weight_index -1
    columns = max(bone.weight_index for bone in skeleton) + 2  # and W may have unused columns
    V, W = rng.standard_normal((500, 3)), rng.random((500, columns))
    T = R.forward_kinematics(R.copy_skeleton_at(skeleton, random_pose(rng, skeleton)))
    skin = BoneMajorSkin(V, skeleton, W, block=64)     # several blocks and a partial last one
    assert np.abs(skin.pose(T) - R.linear_blend_skinning(V, skeleton, T, W)).max() <= TOLERANCE


def test_bone_major_skin_names_a_wrong_argument():
    skeleton = kinlib.bundled_rig("desk-lamp").skeleton
    with pytest.raises(ValueError, match="V must"):
        BoneMajorSkin(np.zeros((4, 2)), skeleton, np.zeros((4, 4)))
    with pytest.raises(ValueError, match="W must"):
        BoneMajorSkin(np.zeros((4, 3)), skeleton, np.zeros((5, 4)))


def test_sparse_skinning_agrees_with_the_reference_on_the_hand():
    rng = np.random.default_rng(0)
    rig = kinlib.bundled_rig("hand")
    T = R.forward_kinematics(R.copy_skeleton_at(rig.skeleton, random_pose(rng, rig.skeleton)))
    indices = np.argsort(-rig.W, axis=1)[:, :4]         # the 4 largest weights of each vertex
    weights = np.take_along_axis(rig.W, indices, axis=1)
    W4 = np.zeros_like(rig.W)
    np.put_along_axis(W4, indices, weights, axis=1)
    bone_of_column = {bone.weight_index: j for j, bone in enumerate(rig.skeleton)}
    bones = np.vectorize(bone_of_column.__getitem__)(indices)
    expected = R.linear_blend_skinning(rig.V, rig.skeleton, T, W4)
    assert np.abs(linear_blend_skinning_sparse(rig.V, T, bones, weights) - expected).max() <= TOLERANCE
