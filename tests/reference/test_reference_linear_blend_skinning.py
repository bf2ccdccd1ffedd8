"""Properties of the reference linear_blend_skinning, on random skeletons.

Oracles, helpers and the derivation of tolerances: reference_oracles.py.
"""
import numpy as np
from hypothesis import assume, given, strategies as st

from autograder import reference
from reference_oracles import posed, deep_copy, assert_same_skeleton, random_rigid
from strategies import QUICK, skeleton_cases


# ---------------------------------------------------------------------------
# linear_blend_skinning
# ---------------------------------------------------------------------------

def skinning_inputs(case, n=None):
    """V (n, 3), posed T (m, 4, 4), W (n, k + extra) with k weighted bones."""
    rng = case.rng
    n = int(rng.integers(1, 20)) if n is None else n
    V = rng.uniform(-3, 3, size=(n, 3))
    T = reference.forward_kinematics(posed(case.skeleton, case.pose(within_limits=False)))
    k = sum(bone.weight_index >= 0 for bone in case.skeleton)
    W = rng.uniform(0, 1, size=(n, k + int(rng.integers(0, 3))))
    return V, T, W


def weighted_bones(skeleton):
    return [j for j, bone in enumerate(skeleton) if bone.weight_index >= 0]


@QUICK
@given(skeleton_cases(1, 8), st.integers(0, 10))
def test_linear_blend_skinning_returns_n_by_3(case, n):
    V, T, W = skinning_inputs(case, n)
    U = reference.linear_blend_skinning(V, case.skeleton, T, W)
    assert isinstance(U, np.ndarray) and U.shape == (n, 3)


@QUICK
@given(skeleton_cases(1, 8))
def test_linear_blend_skinning_matches_the_documented_sum(case):
    V, T, W = skinning_inputs(case)
    expected = np.zeros_like(V)
    for i in range(len(V)):
        for j, bone in enumerate(case.skeleton):
            if bone.weight_index >= 0:
                expected[i] += W[i, bone.weight_index] * (T[j] @ np.append(V[i], 1))[:3]
    np.testing.assert_allclose(reference.linear_blend_skinning(V, case.skeleton, T, W), expected,
                               rtol=0, atol=1e-12 * max(1, np.max(np.abs(expected))))


@QUICK
@given(skeleton_cases(1, 8, weighted_probability=0.9))
def test_linear_blend_skinning_one_hot_weights_give_that_bones_rigid_motion(case):
    V, T, W = skinning_inputs(case)
    for j in weighted_bones(case.skeleton):
        one_hot = np.zeros_like(W)
        one_hot[:, case.skeleton[j].weight_index] = 1
        np.testing.assert_allclose(reference.linear_blend_skinning(V, case.skeleton, T, one_hot),
                                   V @ T[j, :3, :3].T + T[j, :3, 3], rtol=0, atol=1e-12 * 10)


@QUICK
@given(skeleton_cases(1, 8, weighted_probability=0.9))
def test_linear_blend_skinning_identities_with_weights_summing_to_one_give_V(case):
    V, _, W = skinning_inputs(case)
    columns = [case.skeleton[j].weight_index for j in weighted_bones(case.skeleton)]
    assume(columns)
    W[:, columns] /= W[:, columns].sum(axis=1, keepdims=True)
    identities = np.broadcast_to(np.eye(4), (case.m, 4, 4)).copy()
    np.testing.assert_allclose(reference.linear_blend_skinning(V, case.skeleton, identities, W), V,
                               rtol=0, atol=1e-14 * 10 * len(columns))


@QUICK
@given(skeleton_cases(1, 8, weighted_probability=0.5))
def test_linear_blend_skinning_bones_with_weight_index_minus_one_take_no_part(case):
    V, T, W = skinning_inputs(case)
    U = reference.linear_blend_skinning(V, case.skeleton, T, W)
    T_other = T.copy()
    for j, bone in enumerate(case.skeleton):
        if bone.weight_index == -1:
            T_other[j] = random_rigid(case.rng, spread=100) * 7  # anything at all
    np.testing.assert_array_equal(reference.linear_blend_skinning(V, case.skeleton, T_other, W), U)


@QUICK
@given(skeleton_cases(1, 8), st.floats(-3, 3), st.floats(-3, 3))
def test_linear_blend_skinning_is_linear_in_W(case, alpha, beta):
    V, T, W1 = skinning_inputs(case)
    W2 = case.rng.uniform(-1, 1, size=W1.shape)
    skin = lambda W: reference.linear_blend_skinning(V, case.skeleton, T, W)  # noqa: E731
    np.testing.assert_allclose(skin(alpha * W1 + beta * W2), alpha * skin(W1) + beta * skin(W2),
                               rtol=0, atol=1e-12 * 100)


@QUICK
@given(skeleton_cases(1, 8, weighted_probability=0.9))
def test_linear_blend_skinning_does_not_renormalise_the_weights(case):
    V, T, W = skinning_inputs(case)
    columns = [case.skeleton[j].weight_index for j in weighted_bones(case.skeleton)]
    assume(columns)
    W[:, columns] *= 0.5 / W[:, columns].sum(axis=1, keepdims=True)   # rows sum to 0.5
    identities = np.broadcast_to(np.eye(4), (case.m, 4, 4)).copy()
    np.testing.assert_allclose(reference.linear_blend_skinning(V, case.skeleton, identities, W), 0.5 * V,
                               rtol=0, atol=1e-13)
    np.testing.assert_allclose(reference.linear_blend_skinning(V, case.skeleton, T, W),
                               0.5 * reference.linear_blend_skinning(V, case.skeleton, T, 2 * W),
                               rtol=0, atol=1e-12 * 10)


@QUICK
@given(skeleton_cases(1, 8))
def test_linear_blend_skinning_leaves_its_inputs_unchanged(case):
    V, T, W = skinning_inputs(case)
    copies = V.copy(), T.copy(), W.copy(), deep_copy(case.skeleton)
    reference.linear_blend_skinning(V, case.skeleton, T, W)
    for array, copy in zip((V, T, W), copies):
        np.testing.assert_array_equal(array, copy)
    assert_same_skeleton(case.skeleton, copies[3])
