"""The project's own rigs in data/: what data/generate_rigs.py writes, and well made.

The generator is the single source of truth: the committed files must be
exactly what it writes. The other tests check the properties the rigs promise
(closed meshes, smooth weights, skeleton shapes, limits, ...) on the files
as a student's notebook reads them.
"""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from autograder.reference import (catmull_rom_interpolation, forward_kinematics,
                                  linear_blend_skinning, transformed_tips)
import kinlib
from kinlib import children, read_rig, validate_skeleton
from kinlib.read_rig import read_bone_names

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "data"
RIG_NAMES = kinlib.BUNDLED_RIGS
RIG_FILES = sorted(f"{name}.{ext}" for name in RIG_NAMES for ext in ("json", "ply", "dmat"))
ANIMATED = ("robot-arm", "hand", "tentacle")

MIN_VERTICES, MAX_VERTICES = 2_000, 6_000
MAX_FILE_BYTES = 2_500_000
# A rigid assignment (each vertex to its nearest bone) makes a weight jump
# by 1 across the edges where two bones meet. A bound of 1/4 per edge means
# every blend from one bone to the next is spread over at least 4 edges.
MAX_WEIGHT_STEP_PER_EDGE = 0.25


@pytest.fixture(scope="module")
def rigs():
    return {name: read_rig(DATA / f"{name}.json") for name in RIG_NAMES}


def rest_tail(bone):
    return bone.rest_T[:3, 3]


def rest_tip(bone):
    return (bone.rest_T @ [bone.length, 0.0, 0.0, 1.0])[:3]


def directed_edges(F):
    """The three directed edges ``(a, b)`` of every triangle, stacked."""
    return np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])


def component_labels(V, F):
    """Label of the connected component of every vertex (smallest vertex index in it)."""
    edges = directed_edges(F)
    labels = np.arange(len(V))
    while True:
        spread = labels.copy()
        np.minimum.at(spread, edges[:, 0], labels[edges[:, 1]])
        np.minimum.at(spread, edges[:, 1], labels[edges[:, 0]])
        if np.array_equal(spread, labels):
            return labels
        labels = spread


def signed_volumes(V, F):
    """Signed volume of each triangle's tetrahedron with the origin."""
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    return np.sum(a * np.cross(b, c), axis=1) / 6.0


def winding_numbers(points, V, F):
    """Winding number of a closed mesh around each point (1 inside, 0 outside).

    Sum of the solid angles of the triangles seen from the point
    (Van Oosterom and Strackee's formula), divided by 4π.
    """
    result = []
    for point in points:
        a, b, c = V[F[:, 0]] - point, V[F[:, 1]] - point, V[F[:, 2]] - point
        la, lb, lc = (np.sqrt(np.sum(x * x, axis=1)) for x in (a, b, c))
        numerator = np.sum(a * np.cross(b, c), axis=1)
        denominator = (la * lb * lc + np.sum(a * b, axis=1) * lc
                       + np.sum(b * c, axis=1) * la + np.sum(c * a, axis=1) * lb)
        result.append(np.sum(2.0 * np.arctan2(numerator, denominator)) / (4.0 * np.pi))
    return np.array(result)


def roots(skeleton):
    return [i for i, bone in enumerate(skeleton) if bone.parent_index == -1]


def leaves(skeleton):
    return [i for i, kids in enumerate(children(skeleton)) if not kids]


def chain_to_root(skeleton, bone):
    """``bone`` and its ancestors, from ``bone`` up to the root."""
    chain = [bone]
    while skeleton[chain[-1]].parent_index != -1:
        chain.append(skeleton[chain[-1]].parent_index)
    return chain


# ---- the files ------------------------------------------------------------------

def test_committed_rig_files_equal_what_the_generator_writes(tmp_path):
    run = subprocess.run([sys.executable, "-m", "data.generate_rigs", "--out", str(tmp_path)],
                         cwd=REPO, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert sorted(path.name for path in tmp_path.iterdir()) == RIG_FILES
    different = [name for name in RIG_FILES if not _same_file(tmp_path / name, DATA / name)]
    assert different == [], "run `make data` (python -m data.generate_rigs) and commit"


# The weights are sums of floating-point terms whose last bit depends on the
# machine's BLAS and libm (measured: 2.2e-16 between two machines); the
# skeletons and meshes are written exactly.
WEIGHTS_LAST_BITS = 1e-14


def _same_file(fresh: Path, committed: Path) -> bool:
    if fresh.suffix != ".dmat":
        return fresh.read_bytes() == committed.read_bytes()
    from kinlib.dmat import read_dmat
    new, old = read_dmat(fresh), read_dmat(committed)
    return new.shape == old.shape and float(np.max(np.abs(new - old), initial=0.0)) <= WEIGHTS_LAST_BITS


# data/ also holds files other commands compute from the rigs.
OTHER_DATA_FILES = ["ik-optima.json"]   # make optima (autograder.lab.ik_optima)


def test_data_folder_holds_no_rig_files_the_generator_does_not_write():
    bundled = sorted(path.name for path in DATA.iterdir()
                     if path.suffix in (".json", ".ply", ".dmat") and path.name not in OTHER_DATA_FILES)
    assert bundled == RIG_FILES


@pytest.mark.parametrize("name", RIG_FILES)
def test_rig_file_is_small(name):
    assert (DATA / name).stat().st_size < MAX_FILE_BYTES


@pytest.mark.parametrize("name", RIG_NAMES)
def test_rig_loads_and_its_skeleton_is_valid(rigs, name):
    rig = rigs[name]
    validate_skeleton(rig.skeleton, rig.W.shape[1])
    assert rig.W.shape == (len(rig.V), rig.W.shape[1])


# ---- meshes -----------------------------------------------------------------------

@pytest.mark.parametrize("name", RIG_NAMES)
def test_mesh_has_between_2000_and_6000_vertices_all_used(rigs, name):
    rig = rigs[name]
    assert MIN_VERTICES <= len(rig.V) <= MAX_VERTICES
    assert np.array_equal(np.unique(rig.F), np.arange(len(rig.V)))


@pytest.mark.parametrize("name", RIG_NAMES)
def test_mesh_is_closed_and_consistently_oriented(rigs, name):
    # Each directed edge a->b occurs once and its reverse b->a once: every
    # edge is shared by exactly two triangles that traverse it in opposite
    # directions.
    V, F = rigs[name].V, rigs[name].F
    edges = directed_edges(F)
    forward = edges[:, 0] * len(V) + edges[:, 1]
    backward = edges[:, 1] * len(V) + edges[:, 0]
    assert len(np.unique(forward)) == len(forward), "an edge is used twice in one direction"
    assert np.array_equal(np.sort(forward), np.sort(backward)), "an edge has only one triangle"


@pytest.mark.parametrize("name", RIG_NAMES)
def test_mesh_triangles_are_not_degenerate(rigs, name):
    V, F = rigs[name].V, rigs[name].F
    assert np.all(F[:, 0] != F[:, 1]) and np.all(F[:, 1] != F[:, 2]) and np.all(F[:, 2] != F[:, 0])
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    areas = np.sqrt(np.sum(np.cross(b - a, c - a) ** 2, axis=1)) / 2
    assert areas.min() > 1e-9 * areas.max()


@pytest.mark.parametrize("name", RIG_NAMES)
def test_every_closed_component_of_the_mesh_has_outward_normals(rigs, name):
    # A closed, consistently oriented surface encloses a positive volume
    # exactly when its normals point outward.
    V, F = rigs[name].V, rigs[name].F
    labels = component_labels(V, F)
    volumes = np.bincount(labels[F[:, 0]], weights=signed_volumes(V, F))
    components = np.unique(labels)
    assert np.all(volumes[components] > 0)
    assert np.sum(signed_volumes(V, F)) > 0


def test_tentacle_mesh_is_a_single_tube_that_tapers(rigs):
    rig = rigs["tentacle"]
    assert len(np.unique(component_labels(rig.V, rig.F))) == 1
    first, last = rig.skeleton[0], rig.skeleton[leaves(rig.skeleton)[0]]

    def radius_around(bone):  # of the vertices level with the bone: distance from its axis
        along = (rig.V - rest_tail(bone)) @ bone.rest_T[:3, 0]
        level = (along > 0) & (along < bone.length)
        offset = rig.V[level] - rest_tail(bone) - np.outer(along[level], bone.rest_T[:3, 0])
        return np.max(np.sqrt(np.sum(offset**2, axis=1)))

    assert radius_around(last) < 0.5 * radius_around(first)


@pytest.mark.parametrize("name", RIG_NAMES)
def test_bones_lie_inside_the_mesh_at_rest(rigs, name):
    rig = rigs[name]
    points = np.array([point for bone in rig.skeleton
                       for point in (rest_tail(bone), (rest_tail(bone) + rest_tip(bone)) / 2,
                                     rest_tip(bone))])
    winding = winding_numbers(points, rig.V, rig.F)
    assert np.all(winding > 0.5), f"points outside the mesh: {points[winding <= 0.5]}"
    outside = rig.V.max(axis=0) + 0.1  # and the test tells outside from inside
    assert abs(winding_numbers([outside], rig.V, rig.F)[0]) < 0.5


# ---- weights ----------------------------------------------------------------------

@pytest.mark.parametrize("name", RIG_NAMES)
def test_each_bone_has_its_own_weight_column(rigs, name):
    rig = rigs[name]
    columns = sorted(bone.weight_index for bone in rig.skeleton if bone.weight_index >= 0)
    assert columns == list(range(rig.W.shape[1]))


@pytest.mark.parametrize("name", RIG_NAMES)
def test_weights_are_non_negative_and_rows_sum_to_one(rigs, name):
    W = rigs[name].W
    assert W.min() >= 0.0
    assert np.max(np.abs(np.sum(W, axis=1) - 1.0)) <= 1e-12


@pytest.mark.parametrize("name", RIG_NAMES)
def test_weights_change_little_across_each_mesh_edge(rigs, name):
    rig = rigs[name]
    edges = directed_edges(rig.F)
    step = np.max(np.abs(rig.W[edges[:, 0]] - rig.W[edges[:, 1]]))
    assert step <= MAX_WEIGHT_STEP_PER_EDGE


@pytest.mark.parametrize("name", RIG_NAMES)
def test_every_weighted_bone_is_a_main_influence_somewhere(rigs, name):
    # At least a third of some vertex: the bone shares it with at most two
    # others. (The tentacle's tip bones are short next to the blends, so
    # they rarely have a vertex to themselves.)
    assert np.all(rigs[name].W.max(axis=0) >= 1 / 3)


@pytest.mark.parametrize("name", RIG_NAMES)
def test_skinning_the_rest_pose_returns_the_rest_mesh(rigs, name):
    rig = rigs[name]
    T = forward_kinematics(rig.skeleton)
    np.testing.assert_allclose(T, np.broadcast_to(np.eye(4), T.shape), atol=1e-12)
    U = linear_blend_skinning(rig.V, rig.skeleton, T, rig.W)
    np.testing.assert_allclose(U, rig.V, rtol=0, atol=1e-12)


# ---- skeletons ----------------------------------------------------------------------

@pytest.mark.parametrize("name", RIG_NAMES)
def test_rest_frames_are_rigid(rigs, name):
    for bone in rigs[name].skeleton:
        R = bone.rest_T[:3, :3]
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) > 0
        assert np.array_equal(bone.rest_T[3], [0, 0, 0, 1])


@pytest.mark.parametrize("name", RIG_NAMES)
def test_child_tails_meet_parent_tips_at_rest(rigs, name):
    skeleton = rigs[name].skeleton
    for bone in skeleton:
        if bone.parent_index >= 0:
            np.testing.assert_allclose(rest_tail(bone), rest_tip(skeleton[bone.parent_index]),
                                       rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", RIG_NAMES)
def test_bones_have_positive_length_and_one_root(rigs, name):
    skeleton = rigs[name].skeleton
    assert all(bone.length > 0 for bone in skeleton)
    assert len(roots(skeleton)) == 1


@pytest.mark.parametrize("name", RIG_NAMES)
def test_joint_limits_contain_the_rest_pose(rigs, name):
    for bone in rigs[name].skeleton:
        assert np.all(bone.xzx_min <= 0) and np.all(bone.xzx_max >= 0)
        assert np.all(bone.xzx == 0)


def test_robot_arm_has_a_base_twist_and_hinges_that_only_bend(rigs):
    skeleton = rigs["robot-arm"].skeleton
    assert len(skeleton) >= 6
    assert all(len(kids) <= 1 for kids in children(skeleton))  # a chain

    def moves(bone, angle):  # does this joint allow the angle (0, 1, 2) to change?
        return bone.xzx_min[angle] < bone.xzx_max[angle]

    kinds = [(moves(b, 0) or moves(b, 2), moves(b, 1)) for b in skeleton]
    hinges = [i for i, (twist, bend) in enumerate(kinds) if bend and not twist]
    twists = [i for i, (twist, bend) in enumerate(kinds) if twist and not bend]
    assert len(hinges) >= 3 and len(twists) >= 2
    first_joint = next(i for i, kind in enumerate(kinds) if any(kind))
    assert first_joint in twists, "the lowest joint of the arm turns it about the vertical"


def test_desk_lamp_has_4_or_5_bones_and_its_head_is_the_ik_effector(rigs):
    rig = rigs["desk-lamp"]
    assert 4 <= len(rig.skeleton) <= 5
    assert rig.ik_constraints.tolist() == leaves(rig.skeleton)
    assert len(rig.ik_constraints) == 1
    assert any(np.any(b.xzx_min != b.xzx_max) for b in rig.skeleton)


def test_hand_is_a_tree_branching_into_five_fingers(rigs):
    rig = rigs["hand"]
    skeleton = rig.skeleton
    assert len(skeleton) >= 15
    kids = children(skeleton)
    branch = max(range(len(skeleton)), key=lambda i: len(kids[i]))
    assert len(kids[branch]) >= 5
    tips = leaves(skeleton)
    assert len(tips) == 5
    for tip in tips:  # each finger: at least 3 bones below the branching bone
        chain = chain_to_root(skeleton, tip)
        assert branch in chain and chain.index(branch) >= 3


def test_hand_ik_effectors_are_the_five_fingertips(rigs):
    rig = rigs["hand"]
    assert sorted(rig.ik_constraints.tolist()) == leaves(rig.skeleton)


def test_positive_bends_curl_the_fingers_toward_the_palm(rigs):
    # The hand lies palm down: curling moves a fingertip down (-y).
    rig = rigs["hand"]
    skeleton = [bone.copy() for bone in rig.skeleton]
    for tip in rig.ik_constraints:
        rest_height = transformed_tips(skeleton, [tip])[1]
        for j in chain_to_root(skeleton, tip)[:-1]:  # every bone of the finger
            if skeleton[j].xzx_max[1] > 0:
                skeleton[j].xzx = np.array([0.0, 20.0, 0.0])
                assert transformed_tips(skeleton, [tip])[1] < rest_height - 1e-3
                skeleton[j].xzx = np.zeros(3)


def test_tentacle_is_a_chain_of_at_least_20_tapering_bones(rigs):
    rig = rigs["tentacle"]
    skeleton = rig.skeleton
    assert len(skeleton) >= 20
    assert all(len(kids) <= 1 for kids in children(skeleton))
    chain = chain_to_root(skeleton, leaves(skeleton)[0])[::-1]
    assert len(chain) == len(skeleton)
    lengths = [skeleton[j].length for j in chain]
    assert all(a >= b for a, b in zip(lengths, lengths[1:])) and lengths[-1] < lengths[0]
    assert rig.ik_constraints.tolist() == [chain[-1]]


# ---- animations ---------------------------------------------------------------------

@pytest.mark.parametrize("name", ANIMATED)
def test_animation_lasts_seconds_and_moves_several_bones(rigs, name):
    rig = rigs[name]
    animated = [keys for keys in rig.fk_anim if keys]
    assert len(animated) >= 3
    assert rig.duration >= 3.0
    assert all(np.any([np.any(x != keys[0][1]) for _, x in keys]) for keys in animated)


@pytest.mark.parametrize("name", RIG_NAMES)
def test_key_times_are_sorted_and_start_at_zero(rigs, name):
    for keys in rigs[name].fk_anim:
        times = [t for t, _ in keys]
        assert times == sorted(set(times))
        assert not times or times[0] == 0.0


@pytest.mark.parametrize("name", RIG_NAMES)
def test_every_key_is_within_the_joint_limits(rigs, name):
    rig = rigs[name]
    for bone, keys in zip(rig.skeleton, rig.fk_anim):
        for t, xzx in keys:
            assert np.all(bone.xzx_min <= xzx) and np.all(xzx <= bone.xzx_max), (t, xzx)


@pytest.mark.parametrize("name", ANIMATED)
def test_animation_between_the_keys_stays_within_the_joint_limits(rigs, name):
    # Catmull-Rom interpolation may overshoot the keys; the keys leave room.
    rig = rigs[name]
    for bone, keys in zip(rig.skeleton, rig.fk_anim):
        if keys:
            for t in np.arange(0.0, rig.duration, 0.05):
                xzx = catmull_rom_interpolation(keys, t)
                assert np.all(bone.xzx_min <= xzx) and np.all(xzx <= bone.xzx_max), (t, xzx)


def test_kinlib_bundled_rigs_names_exactly_the_generated_rigs():
    from data.generate_rigs import RIGS
    assert tuple(RIGS) == kinlib.BUNDLED_RIGS
    for name in kinlib.BUNDLED_RIGS:
        assert len(kinlib.bundled_rig(name).skeleton) > 0


def test_every_generated_bone_has_a_distinct_name_and_the_hands_follow_its_fingers(rigs):
    from data.generate_rigs import FINGERS
    for name, rig in rigs.items():
        names = read_bone_names(DATA / f"{name}.json")
        assert names is not None and len(names) == len(rig.skeleton) == len(set(names)), name
    hand = read_bone_names(DATA / "hand.json")
    for finger in FINGERS:   # metacarpal 0 in the palm, then the phalanges, each the child of the one before
        bones = [hand.index(f"{finger} {j}") for j in range(4)]
        assert [rigs["hand"].skeleton[b].parent_index for b in bones[1:]] == bones[:3], finger
    assert hand[rigs["hand"].skeleton[hand.index("thumb 1")].parent_index] == "wrist"
