"""Properties of the reference euler_angles_to_transform, on random skeletons.

Oracles, helpers and the derivation of tolerances: reference_oracles.py.
"""
import math

import numpy as np
from hypothesis import given, strategies as st

from autograder import reference
from reference_oracles import DEG, X_AXIS, Y_AXIS, Z_AXIS, rotation_xzx, assert_rigid
from strategies import QUICK, angle_triples


# ---------------------------------------------------------------------------
# euler_angles_to_transform
# ---------------------------------------------------------------------------

@QUICK
@given(angle_triples)
def test_euler_angles_to_transform_is_a_homogeneous_rotation(xzx):
    T = reference.euler_angles_to_transform(xzx)
    assert T.shape == (4, 4)
    assert_rigid(T, atol=1e-13)
    np.testing.assert_array_equal(T[:3, 3], 0)


@QUICK
@given(angle_triples)
def test_euler_angles_to_transform_equals_rx3_rz2_rx1_by_rodrigues(xzx):
    np.testing.assert_allclose(reference.euler_angles_to_transform(xzx)[:3, :3],
                               rotation_xzx(xzx), rtol=0, atol=1e-13)


@QUICK
@given(angle_triples)
def test_euler_angles_to_transform_accepts_lists(xzx):
    np.testing.assert_array_equal(reference.euler_angles_to_transform(list(xzx)),
                                  reference.euler_angles_to_transform(xzx))


def test_euler_angles_to_transform_takes_degrees_and_applies_theta1_first():
    E = lambda *xzx: reference.euler_angles_to_transform(xzx)[:3, :3]  # noqa: E731
    np.testing.assert_allclose(E(0, 90, 0) @ X_AXIS, Y_AXIS, atol=1e-15)   # bend: x -> y
    np.testing.assert_allclose(E(90, 0, 0) @ Y_AXIS, Z_AXIS, atol=1e-15)   # twist: y -> z
    np.testing.assert_allclose(E(0, 0, 90) @ Y_AXIS, Z_AXIS, atol=1e-15)
    np.testing.assert_allclose(E(0, 180, 0) @ X_AXIS, -X_AXIS, atol=1e-15)
    np.testing.assert_allclose(E(0, 30, 0) @ X_AXIS, [math.cos(DEG * 30), math.sin(DEG * 30), 0],
                               atol=1e-15)
    # order: (90, 90, 0) twists first then bends, (0, 90, 90) bends then twists
    np.testing.assert_allclose(E(90, 90, 0) @ Y_AXIS, Z_AXIS, atol=1e-15)
    np.testing.assert_allclose(E(0, 90, 90) @ X_AXIS, Z_AXIS, atol=1e-15)
    np.testing.assert_allclose(E(0, 0, 0), np.eye(3), atol=0)


@QUICK
@given(st.floats(-720, 720), st.floats(-720, 720))
def test_euler_twists_add_up_when_the_bend_is_zero(t1, t3):
    np.testing.assert_allclose(reference.euler_angles_to_transform([t1, 0, t3]),
                               reference.euler_angles_to_transform([t1 + t3, 0, 0]), atol=1e-13)
