"""The fast paths of the solvers and benchmarks agree with the reference.

autograder/lab/compiled_ik.py (CasADi-compiled IK problem) and
autograder/lab/batched.py (FK over many poses, bone-major and sparse skinning)
must give the reference's numbers to rounding: 1e-12 on the rigs' scale.
Speed is measured in tests/benchmarks/, never asserted here.
"""
import numpy as np
import pytest

import kinlib
from autograder import reference
from autograder.lab import batched
from autograder.lab.batched import (BoneMajorSkin, SparseSkin, forward_kinematics_batched,
                                    linear_blend_skinning_sparse)
from autograder.lab.compiled_ik import CompiledIKProblem
from autograder.lab.solvers import IKProblem, gauss_newton, levenberg_marquardt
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
    targets = reference.transformed_tips(reference.copy_skeleton_at(rig.skeleton, random_pose(np.random.default_rng(0),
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
    expected = np.array([reference.forward_kinematics(reference.copy_skeleton_at(skeleton, a)) for a in A])
    assert np.abs(forward_kinematics_batched(skeleton, A) - expected).max() <= TOLERANCE


@pytest.mark.parametrize("seed", range(4))
def test_bone_major_skin_agrees_with_the_reference(seed):
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng, 7)                  # some bones have weight_index -1
    columns = max(bone.weight_index for bone in skeleton) + 2  # and W may have unused columns
    V, W = rng.standard_normal((500, 3)), rng.random((500, columns))
    T = reference.forward_kinematics(reference.copy_skeleton_at(skeleton, random_pose(rng, skeleton)))
    skin = BoneMajorSkin(V, skeleton, W, block=64)     # several blocks and a partial last one
    assert np.abs(skin.pose(T) - reference.linear_blend_skinning(V, skeleton, T, W)).max() <= TOLERANCE


def test_bone_major_skin_names_a_wrong_argument():
    skeleton = kinlib.bundled_rig("desk-lamp").skeleton
    with pytest.raises(ValueError, match="V must"):
        BoneMajorSkin(np.zeros((4, 2)), skeleton, np.zeros((4, 4)))
    with pytest.raises(ValueError, match="W must"):
        BoneMajorSkin(np.zeros((4, 3)), skeleton, np.zeros((5, 4)))


def test_sparse_skinning_agrees_with_the_reference_on_the_hand():
    rng = np.random.default_rng(0)
    rig = kinlib.bundled_rig("hand")
    T = reference.forward_kinematics(reference.copy_skeleton_at(rig.skeleton, random_pose(rng, rig.skeleton)))
    indices = np.argsort(-rig.W, axis=1)[:, :4]         # the 4 largest weights of each vertex
    weights = np.take_along_axis(rig.W, indices, axis=1)
    W4 = np.zeros_like(rig.W)
    np.put_along_axis(W4, indices, weights, axis=1)
    bone_of_column = {bone.weight_index: j for j, bone in enumerate(rig.skeleton)}
    bones = np.vectorize(bone_of_column.__getitem__)(indices)
    expected = reference.linear_blend_skinning(rig.V, rig.skeleton, T, W4)
    assert np.abs(linear_blend_skinning_sparse(rig.V, T, bones, weights) - expected).max() <= TOLERANCE


def random_sparse_rig(seed, n=300, k=4):
    """(V, T, indices, weights, expected): a random skeleton, k distinct weighted bones per vertex.

    ``indices`` is a strided view (as ``np.argpartition(...)[:, :k]`` gives),
    ``expected`` the reference with the matching dense W.
    """
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng, 9)
    weighted = np.array([j for j, bone in enumerate(skeleton) if bone.weight_index != -1])
    while len(weighted) < k:                            # random_skeleton may weight fewer bones
        skeleton = random_skeleton(rng, 9)
        weighted = np.array([j for j, bone in enumerate(skeleton) if bone.weight_index != -1])
    T = reference.forward_kinematics(reference.copy_skeleton_at(skeleton, random_pose(rng, skeleton)))
    V = rng.standard_normal((n, 3))
    indices = weighted[np.argpartition(rng.random((n, len(weighted))), k - 1, axis=1)][:, :k]
    indices = np.ascontiguousarray(indices.T).T          # non-contiguous, like the bench's
    weights = rng.random((n, k))
    W = np.zeros((n, max(bone.weight_index for bone in skeleton) + 1))
    columns = np.array([bone.weight_index for bone in skeleton])[indices]
    np.put_along_axis(W, columns, weights, axis=1)
    return V, T, indices, weights, reference.linear_blend_skinning(V, skeleton, T, W)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("k", [1, 4])
def test_sparse_skinning_agrees_with_the_reference_on_random_rigs(seed, k):
    V, T, indices, weights, expected = random_sparse_rig(seed, k=k)
    U = linear_blend_skinning_sparse(V, T, indices, weights)
    assert U.shape == (len(V), 3) and U.flags.c_contiguous
    assert np.abs(U - expected).max() <= TOLERANCE
    assert np.abs(linear_blend_skinning_sparse(V, T, indices.astype(np.int32), weights) - expected).max() \
        <= TOLERANCE


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("block, threads", [(64, 1), (64, 2), (7, 2), (100_000, 1)])
def test_sparse_skin_agrees_with_the_reference_at_many_poses(seed, block, threads):
    """Several blocks and a partial last one (or one block), one thread or two, pose after pose."""
    V, T, indices, weights, expected = random_sparse_rig(seed, n=301)
    skin = SparseSkin(V, indices, weights, block=block, threads=min(threads, batched._THREADS))
    for scale in (1.0, 0.5, 1.0):                       # a pose must not see the previous one's buffers
        Ts = T.copy()
        Ts[:, :3, 3] *= scale
        moved = expected if scale == 1.0 else linear_blend_skinning_sparse(V, Ts, indices, weights)
        assert np.abs(skin.pose(Ts) - moved).max() <= TOLERANCE
    assert np.abs(skin.pose(np.concatenate([T, T[:2]])) - expected).max() <= TOLERANCE  # unused bones


def test_sparse_skin_without_the_private_scipy_loops(monkeypatch):
    """The public scipy.sparse fallback (a scipy without ``_sparsetools``) gives the same skin."""
    V, T, indices, weights, expected = random_sparse_rig(0, n=130)
    monkeypatch.setattr(batched, "_sparsetools", None)
    assert np.abs(SparseSkin(V, indices, weights, block=32).pose(T) - expected).max() <= TOLERANCE
    assert np.abs(linear_blend_skinning_sparse(V, T, indices, weights) - expected).max() <= TOLERANCE


def test_sparse_skinning_reads_any_layout():
    """Transposed views, int32/uint8 indices and float32 weights give the same skin."""
    V, T, indices, weights, expected = random_sparse_rig(1, n=200)
    Vt, Wt = np.asfortranarray(V), np.asfortranarray(weights)
    for function in (linear_blend_skinning_sparse, lambda *a: SparseSkin(a[0], *a[2:], block=16).pose(a[1])):
        assert np.abs(function(Vt, T, indices.astype(np.uint8), Wt) - expected).max() <= TOLERANCE
        U = function(V[::-1], T, indices[::-1].astype(np.int32), weights[::-1])
        assert np.abs(U[::-1] - expected).max() <= TOLERANCE
    W32 = weights.astype(np.float32)
    assert np.abs(linear_blend_skinning_sparse(V, T, indices, W32)
                  - SparseSkin(V, indices, W32.astype(float)).pose(T)).max() <= TOLERANCE


def test_sparse_skinning_of_nothing():
    T = np.tile(np.eye(4), (3, 1, 1))
    assert linear_blend_skinning_sparse(np.zeros((0, 3)), T, np.zeros((0, 4), int), np.zeros((0, 4))).shape \
        == (0, 3)
    assert np.array_equal(linear_blend_skinning_sparse(np.ones((5, 3)), T, np.zeros((5, 0), int),
                                                       np.zeros((5, 0))), np.zeros((5, 3)))


def test_sparse_skinning_names_a_wrong_argument():
    V, T, indices, weights, _ = random_sparse_rig(0, n=10)
    bad = [
        ("V must", dict(V=np.zeros((10, 2)))),
        ("indices must be \\(n, k\\)", dict(indices=indices[:9])),
        ("indices must be integers", dict(indices=indices.astype(float))),
        ("weights must", dict(weights=weights[:, :3])),
        ("indices must be bone numbers >= 0", dict(indices=np.where(indices == indices[0, 0], -1, indices))),
        ("indices must be bone numbers in",
         dict(indices=np.where(indices == indices[0, 0], len(T), indices))),
        ("T must be", dict(T=T[:, :3])),
    ]
    for message, change in bad:
        arguments = dict(V=V, T=T, indices=indices, weights=weights) | change
        with pytest.raises(ValueError, match="linear_blend_skinning_sparse: " + message):
            linear_blend_skinning_sparse(**arguments)
    skin = SparseSkin(V, indices, weights)
    with pytest.raises(ValueError, match="SparseSkin.pose: T must have a transform for every bone"):
        skin.pose(T[:int(indices.max())])
    with pytest.raises(ValueError, match="SparseSkin.pose: T must be"):
        skin.pose(T[:, :3])
    with pytest.raises(ValueError, match="SparseSkin: block must"):
        SparseSkin(V, indices, weights, block=0)
    with pytest.raises(ValueError, match="SparseSkin: threads must"):
        SparseSkin(V, indices, weights, threads=0)
