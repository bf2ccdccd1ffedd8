"""RigView's camera framing and IK markers, in the kernel only (no browser).

The camera is framed to a sphere that holds every point the rig can reach
within its joint limits (``geometry.reach_radius``): sampled poses within the
limits, and at their corners, never leave it, and the sphere fits the
camera's field of view. The markers (``markers``) are drawn over the skin:
no depth test, transparent at full opacity and a later render order than the
see-through skin, so three.js never blends the skin over them.
"""
import numpy as np
import pytest

import kinlib
from kinlib.views import RigView
from posed_rigs import reached_points
from kinlib.views.colours import EFFECTOR_COLOUR, OKABE_ITO, TARGET_COLOUR
from kinlib.views.markers import RING_INNER
from kinlib.views.rig_view import FIELD_OF_VIEW


@pytest.fixture(scope="module")
def views():
    return {name: RigView(kinlib.bundled_rig(name), projector=True) for name in kinlib.BUNDLED_RIGS}


def poses_within_limits(rig, count, seed=0):
    """``count`` random poses within the limits (±180° where there are none), then
    poses with every angle at one of its limits (the far corners of the box)."""
    rng = np.random.default_rng(seed)
    low = np.concatenate([np.maximum(b.xzx_min, -180) for b in rig.skeleton])
    high = np.concatenate([np.minimum(b.xzx_max, 180) for b in rig.skeleton])
    inside = rng.uniform(low, high, size=(count, len(low)))
    corners = np.where(rng.random((count, len(low))) < 0.5, low, high)
    return np.vstack([inside, corners])


@pytest.mark.parametrize("name", kinlib.BUNDLED_RIGS)
def test_every_pose_within_the_limits_stays_in_the_framed_sphere(name, views):
    view = views[name]
    rig = view.rig
    farthest = 0.0
    for A in poses_within_limits(rig, 40):
        farthest = max(farthest, float(np.linalg.norm(reached_points(rig, A) - view.centre,
                                                      axis=1).max()))
    print(f"{name}: farthest sampled point {farthest:.3f}, framed sphere {view.reach:.3f} "
          f"({farthest / view.reach:.0%} of it), rest radius {view.scale:.3f}")
    assert farthest <= view.reach * (1 + 1e-9)
    assert view.reach >= view.scale


def test_a_chain_turning_round_its_root_is_bounded_by_its_length():
    """Two bones of length 1 in a row, free joints: the tip reaches 2 from the root's
    pivot, so round the rest box's centre (1, 0, 0) the sphere needs radius 3: no less."""
    step = np.eye(4)
    step[0, 3] = 1.0
    bones = [kinlib.Bone(-1, -1, np.eye(4), 1.0), kinlib.Bone(0, -1, step, 1.0)]
    rig = kinlib.Rig(np.zeros((0, 3)), np.zeros((0, 3), dtype=int), bones, name="two")
    view = RigView(rig, show_mesh=False)
    assert np.allclose(view.centre, [1, 0, 0])
    assert view.reach == pytest.approx(3.0)
    # A root whose limits allow only 0 does not turn: then only the second bone turns,
    # round its pivot (1, 0, 0), the centre: its tip stays 1 from it, as does the root.
    bones[0].xzx_min = bones[0].xzx_max = np.zeros(3)
    assert RigView(rig, show_mesh=False).reach == pytest.approx(1.0)


def test_the_framed_sphere_fits_the_cameras_field_of_view(views):
    for name, view in views.items():
        distance = np.linalg.norm(view.camera.position)
        half_angle = np.radians(FIELD_OF_VIEW) / 2
        assert np.arcsin(view.reach / distance) <= half_angle + 1e-9, name
        assert view.camera.near < distance - view.reach and view.camera.far > distance + view.reach


def test_markers_are_drawn_after_the_skin_without_depth_test(views):
    view = views["hand"]
    skin = view.mesh
    assert skin.material.transparent and skin.material.opacity < 1
    for marker in view.effector_dots + view.target_dots:
        material = marker.material
        assert material.depthTest is False and material.depthWrite is False
        # transparent at full opacity: in three.js's transparent list, after the skin
        assert material.transparent is True and material.opacity == 1.0
        assert marker.renderOrder > skin.renderOrder
    for link in view.target_links + [view.target_lines]:
        assert link.renderOrder < min(m.renderOrder for m in view.effector_dots + view.target_dots)


def test_effector_and_target_differ_in_shape_and_okabe_ito_colour(views):
    view = views["hand"]
    dot, ring = view.effector_dots[0], view.target_dots[0]
    assert type(dot.geometry).__name__ == "SphereBufferGeometry"
    assert type(ring.material).__name__ == "ShaderMaterial" and "discard" in ring.material.fragmentShader
    assert dot.geometry.radius < ring.geometry.radius * RING_INNER, "the dot does not fit the hole"
    assert dot.material.color == EFFECTOR_COLOUR and EFFECTOR_COLOUR in OKABE_ITO.values()
    assert TARGET_COLOUR in OKABE_ITO.values() and TARGET_COLOUR != EFFECTOR_COLOUR
    r, g, b = (int(TARGET_COLOUR[i:i + 2], 16) / 255 for i in (1, 3, 5))
    assert f"vec3({r:.4f}, {g:.4f}, {b:.4f})" in ring.material.fragmentShader
