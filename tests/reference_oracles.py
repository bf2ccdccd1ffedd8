"""Independent oracles and helpers for the properties of the reference solutions.

The property tests are one module per function (tests/reference/test_*.py),
each test named after the property it checks. Skeletons come from
``kinlib.random_skeleton`` through ``strategies``: random forests (often
several roots), bones in shuffled order (parents after children), zero-length
bones and a mix of joint limits. Whatever the tests compare against is built
here independently of the reference code (rotations by Rodrigues' formula,
forward kinematics by recursion with ``np.linalg.inv``, tips by the
definition), so a wrong reference cannot agree with itself.

Tolerances of finite-difference checks are derived, not guessed: see
``tip_rounding`` and ``jacobian_error_bound``.
"""
import math

import numpy as np

from autograder import reference
from kinlib import Bone
from kinlib.assignment.kinematics_jacobian import H as JACOBIAN_STEP
from kinlib.random_skeleton import random_rotation

EPS = np.finfo(float).eps
DEG = math.pi / 180  # radians per degree
X_AXIS, Y_AXIS, Z_AXIS = np.eye(3)


# ---------------------------------------------------------------------------
# Independent oracles and helpers
# ---------------------------------------------------------------------------

def rodrigues(axis, degrees):
    """Rotation by ``degrees`` about ``axis``: I + sin φ K + (1 - cos φ) K²."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    phi = math.radians(degrees)
    return np.eye(3) + math.sin(phi) * K + (1 - math.cos(phi)) * K @ K


def rotation_xzx(xzx):
    """Rx(θ3) Rz(θ2) Rx(θ1) by Rodrigues' formula."""
    t1, t2, t3 = np.asarray(xzx, dtype=float)
    return rodrigues(X_AXIS, t3) @ rodrigues(Z_AXIS, t2) @ rodrigues(X_AXIS, t1)


def homogeneous(R3, t=(0, 0, 0)):
    T = np.eye(4)
    T[:3, :3] = R3
    T[:3, 3] = t
    return T


def posed(skeleton, A):
    """New bones with ``xzx = A[3i:3i+3]`` (not using copy_skeleton_at)."""
    A = np.asarray(A, dtype=float)
    return [Bone(b.parent_index, b.weight_index, b.rest_T, b.length,
                 A[3 * i:3 * i + 3], b.xzx_min, b.xzx_max)
            for i, b in enumerate(skeleton)]


def angles_of(skeleton):
    return np.concatenate([bone.xzx for bone in skeleton])


def limits_of(skeleton):
    return (np.concatenate([bone.xzx_min for bone in skeleton]),
            np.concatenate([bone.xzx_max for bone in skeleton]))


def fk_by_definition(skeleton):
    """T_i = T_parent @ rest_T_i @ E(xzx_i) @ inv(rest_T_i), by recursion."""
    memo = {}

    def T(i):
        if i not in memo:
            bone = skeleton[i]
            parent = np.eye(4) if bone.parent_index == -1 else T(bone.parent_index)
            memo[i] = (parent @ bone.rest_T @ homogeneous(rotation_xzx(bone.xzx))
                       @ np.linalg.inv(bone.rest_T))
        return memo[i]

    return np.array([T(i) for i in range(len(skeleton))]).reshape(len(skeleton), 4, 4)


def rest_tail(bone):
    return bone.rest_T[:3, 3]


def rest_tip(bone):
    return (bone.rest_T @ [bone.length, 0, 0, 1])[:3]


def apply(T, point):
    return T[:3, :3] @ point + T[:3, 3]


def descendants(skeleton, j):
    """Bone j and every bone below it."""
    below = {j}
    changed = True
    while changed:
        changed = False
        for i, bone in enumerate(skeleton):
            if i not in below and bone.parent_index in below:
                below.add(i)
                changed = True
    return below


def ancestors(skeleton, b):
    """Bone b and every bone above it."""
    above = []
    while b != -1:
        above.append(b)
        b = skeleton[b].parent_index
    return set(above)


def depth(skeleton):
    """Number of bones on the longest path from a root."""
    return max(len(ancestors(skeleton, i)) for i in range(len(skeleton)))


def deep_copy(skeleton):
    return [bone.copy() for bone in skeleton]


def assert_same_skeleton(actual, expected):
    assert len(actual) == len(expected)
    for i, (a, e) in enumerate(zip(actual, expected)):
        assert a == e, f"bone {i} changed: {a!r} != {e!r}"


def assert_rigid(T, atol=1e-12):
    R3 = T[:3, :3]
    np.testing.assert_allclose(R3.T @ R3, np.eye(3), rtol=0, atol=atol)
    assert abs(np.linalg.det(R3) - 1) < atol
    np.testing.assert_array_equal(T[3], [0, 0, 0, 1])


def random_rigid(rng, spread=3.0):
    return homogeneous(random_rotation(rng), rng.uniform(-spread, spread, 3))


def coordinate_scale(skeleton, T=None):
    """Largest coordinate magnitude met while posing (at least 1)."""
    T = fk_by_definition(skeleton) if T is None else T
    points = [rest_tail(b) for b in skeleton] + [rest_tip(b) for b in skeleton]
    points += [apply(T[i], rest_tip(b)) for i, b in enumerate(skeleton)]
    return max(1.0, max(np.max(np.abs(p)) for p in points))


# --- Error budget of computed tips: tip_rounding (rounding), reach (derivatives) ---

def tip_rounding(skeleton, scale):
    """Absolute rounding error allowed in one tip coordinate: 8 (4D + 4) eps X.

    A pose tip is a product of 4 homogeneous 4x4 matrices per bone on its path
    from the root (T_parent, rest_T, E, inv(rest_T)) applied to a point. Rotation
    entries are <= 1 in magnitude and translations <= X (the coordinate scale,
    ``scale``), so each product adds an error of at most ~4 eps X per entry (sums
    of 4 products, gamma_4 ~ 4 eps); along a path of D bones (``depth``) that is
    ~(4D + 4) products. We allow twice that.
    """
    return 8 * (4 * depth(skeleton) + 4) * EPS * scale


def reach(skeleton, b):
    """max over bones j of |x_b - p_j| (pose tip of b, pose tail of j), >= 1e-3.

    It bounds the derivatives of a tip. As a function of one angle θ_j (degrees),
    with all others fixed, the tip x_b turns rigidly about a fixed axis through
    the pose tail p_j of bone j (T_j = A Rw(θ_j) B with A, B fixed; every
    descendant's T is T_j @ fixed). So x_b(θ) = p + Rot(θ·π/180)(x_b(0) - p) and

        |d^k x_b / dθ_j^k| <= (π/180)^k r,   r = distance of x_b from the axis
                                               <= |x_b - p_j| <= reach

    (length per degree^k).
    """
    T = fk_by_definition(skeleton)
    tails = np.array([apply(T[j], rest_tail(bone)) for j, bone in enumerate(skeleton)])
    tips = [apply(T[i], rest_tip(skeleton[i])) for i in np.atleast_1d(b)]
    return max(1e-3, max(np.max(np.linalg.norm(tails - tip, axis=1)) for tip in tips))


def jacobian_error_bound(r, delta, h_central):
    """Bound on |J_reference - central difference| for one entry.

    Reference (forward differences, step H): truncation <= H/2 max|x''|
    <= H/2 (π/180)² r; rounding: two tips, each off by <= delta, divided by H:
    <= 2 delta / H.
    Test (central differences, step h): truncation <= h²/6 max|x'''|
    <= h²/6 (π/180)³ r; rounding <= 2 delta / (2h) = delta / h.
    The two are compared against each other, so their bounds add.
    """
    H = JACOBIAN_STEP
    forward_error = H / 2 * DEG**2 * r + 2 * delta / H
    central = h_central**2 / 6 * DEG**3 * r + delta / h_central
    return forward_error + central


def central_difference(function, a, h):
    """(function(a + h e_j) - function(a - h e_j)) / 2h for every j, as columns."""
    columns = []
    for j in range(a.size):
        e = np.zeros_like(a)
        e[j] = h
        columns.append((np.asarray(function(a + e)) - np.asarray(function(a - e))) / (2 * h))
    return np.array(columns).T


def effectors_and_targets(case, k_max=3):
    k = int(case.rng.integers(1, k_max + 1))
    b = case.bones(k)
    targets = case.rng.uniform(-3, 3, size=3 * k)
    return b, targets


CENTRAL_STEP = 1e-4  # degrees


class Counting:
    """Wrap a function and count its calls."""

    def __init__(self, function):
        self.function, self.calls = function, 0

    def __call__(self, *args):
        self.calls += 1
        return self.function(*args)


def ik_problem(case):
    b, q = effectors_and_targets(case)
    f, grad_f, proj_z = reference.end_effectors_objective_and_gradient(case.skeleton, b, q)
    return f, grad_f, proj_z, case.pose()
