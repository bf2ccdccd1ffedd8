"""validate_skeleton, topological_order, children, and the Bone / Rig data model,
on skeletons built in memory."""
import math

import numpy as np
import pytest

from kinlib import Bone, Rig, RigError, children, topological_order, validate_skeleton
from kinlib.validate_skeleton import FILE_FIELD_NAMES, RIGID_TOLERANCE


# ---- a valid skeleton: a tree of 6 bones ---------------------------------------

def rigid(axis, degrees, tail):
    """A rigid 4x4: rotation by ``degrees`` about ``axis`` ("x" or "z"), then ``tail``."""
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    T = np.eye(4)
    if axis == "z":
        T[:2, :2] = [[c, -s], [s, c]]
    else:
        T[1:3, 1:3] = [[c, -s], [s, c]]
    T[:3, 3] = tail
    return T


def tree() -> list[Bone]:
    """0 is the root; 1-2 and 3-(4, 5) are its two branches."""
    return [
        Bone(-1, -1, np.eye(4), 1.0),
        Bone(0, 0, rigid("z", 30, (1, 0, 0)), 0.8, xzx_min=[-90, -45, 0], xzx_max=[90, 45, 0]),
        Bone(1, 1, rigid("z", 60, (1.7, 0.4, 0)), 0.5, xzx=[10, 20, 30]),
        Bone(0, 2, rigid("x", 45, (1, 0, 0)), 0.6),
        Bone(3, 3, rigid("x", 90, (1.6, 0, 0)), 0.3, xzx_min=[0, 0, 0], xzx_max=[0, 0, 0]),
        Bone(3, 4, rigid("z", -20, (1.6, 0, 0)), 0.0),
    ]


def shuffled(skeleton, order):
    """The same skeleton with bone ``order[k]`` moved to place ``k``."""
    new_index = {old: new for new, old in enumerate(order)}
    bones = []
    for old in order:
        bone = skeleton[old].copy()
        if bone.parent_index != -1:
            bone.parent_index = new_index[bone.parent_index]
        bones.append(bone)
    return bones


SHUFFLE = [4, 2, 5, 1, 3, 0]  # every child comes before its parent


def test_the_valid_skeleton_passes():
    assert validate_skeleton(tree()) is None
    assert validate_skeleton(tree(), weight_columns=5) is None


def test_a_valid_skeleton_in_shuffled_order_passes():
    skeleton = shuffled(tree(), SHUFFLE)
    assert any(bone.parent_index > i for i, bone in enumerate(skeleton))
    validate_skeleton(skeleton, weight_columns=5)


def test_a_forest_of_two_roots_passes():
    skeleton = tree()
    skeleton[3].parent_index = -1
    validate_skeleton(skeleton)


def test_infinite_limits_mean_no_limit_and_pass():
    skeleton = tree()
    assert np.all(skeleton[0].xzx_min == -np.inf) and np.all(skeleton[0].xzx_max == np.inf)
    validate_skeleton(skeleton)


def test_nearly_rigid_rest_frames_pass():
    skeleton = tree()
    skeleton[2].rest_T[:3, :3] *= 1 + RIGID_TOLERANCE / 10
    skeleton[3].rest_T = skeleton[3].rest_T.astype(np.float32).astype(float)
    validate_skeleton(skeleton)


def test_validate_skeleton_does_not_change_the_skeleton():
    skeleton = tree()
    validate_skeleton(skeleton)
    assert skeleton == tree()


# ---- rejections: each names skeleton[i].field ----------------------------------

def setter(i, attr, value):
    """Edit: bone ``i``'s ``attr`` becomes ``value``."""
    return lambda skeleton: setattr(skeleton[i], attr, value)


def entry(i, attr, index, value):
    """Edit: entry ``index`` of bone ``i``'s array ``attr`` becomes ``value``."""
    return lambda skeleton: getattr(skeleton[i], attr).__setitem__(index, value)


def rest_T_times(i, matrix):
    """Edit: bone ``i``'s rest_T is multiplied on the right by ``matrix``."""
    return lambda skeleton: setattr(skeleton[i], "rest_T", skeleton[i].rest_T @ matrix)


SHEAR = np.eye(4)
SHEAR[0, 1] = 0.3

# (id, edit, prefix "skeleton[i].field", fragment of the message, weight_columns)
REJECTIONS = [
    ("parent-out-of-range", setter(2, "parent_index", 6), "skeleton[2].parent_index",
     "6 is not -1 or a bone index in 0..5", None),
    ("parent-below-minus-one", setter(2, "parent_index", -2), "skeleton[2].parent_index",
     "-2 is not -1 or a bone index in 0..5", None),
    ("parent-not-an-integer", setter(2, "parent_index", 1.5), "skeleton[2].parent_index",
     "expected an integer, got 1.5", None),
    ("own-parent", setter(4, "parent_index", 4), "skeleton[4].parent_index",
     "a bone cannot be its own parent", None),
    ("cycle", setter(1, "parent_index", 2), "skeleton[1].parent_index",
     "bone 1 is on a cycle of parents", None),
    ("cycle-of-a-branch", setter(3, "parent_index", 4), "skeleton[3].parent_index",
     "bone 3 is on a cycle of parents", None),
    ("no-root", setter(0, "parent_index", 5), "skeleton",
     "no root: no bone has parent_index -1", None),
    ("rest_T-wrong-shape", setter(2, "rest_T", np.eye(3)), "skeleton[2].rest_T",
     "expected shape (4, 4), got (3, 3)", None),
    ("rest_T-NaN", entry(2, "rest_T", (0, 3), np.nan), "skeleton[2].rest_T",
     "contains NaN or infinity", None),
    ("rest_T-infinite", entry(2, "rest_T", (1, 1), np.inf), "skeleton[2].rest_T",
     "contains NaN or infinity", None),
    ("rest_T-scaled", rest_T_times(2, np.diag([1.0, 1.0, 1.5, 1.0])), "skeleton[2].rest_T",
     "rotation part is not orthonormal", None),
    ("rest_T-sheared", rest_T_times(2, SHEAR), "skeleton[2].rest_T",
     "rotation part is not orthonormal", None),
    ("rest_T-reflected", rest_T_times(2, np.diag([1.0, -1.0, 1.0, 1.0])), "skeleton[2].rest_T",
     "rotation part is a reflection (det < 0)", None),
    ("rest_T-bad-last-row", entry(2, "rest_T", (3, 0), 0.1), "skeleton[2].rest_T",
     "last row must be 0 0 0 1, got [0.1, 0.0, 0.0, 1.0]", None),
    ("length-negative", setter(5, "length", -0.5), "skeleton[5].length",
     "must be a finite number >= 0, got -0.5", None),
    ("length-NaN", setter(5, "length", math.nan), "skeleton[5].length",
     "must be a finite number >= 0, got nan", None),
    ("length-infinite", setter(5, "length", math.inf), "skeleton[5].length",
     "must be a finite number >= 0, got inf", None),
    ("xzx-NaN", entry(2, "xzx", 1, np.nan), "skeleton[2].xzx",
     "contains NaN or infinity", None),
    ("xzx-infinite", entry(2, "xzx", 0, -np.inf), "skeleton[2].xzx",
     "contains NaN or infinity", None),
    ("xzx-wrong-shape", setter(2, "xzx", np.zeros(2)), "skeleton[2].xzx",
     "expected shape (3,), got (2,)", None),
    ("xzx_min-NaN", entry(1, "xzx_min", 2, np.nan), "skeleton[1].xzx_min",
     "contains NaN", None),
    ("xzx_max-NaN", entry(1, "xzx_max", 0, np.nan), "skeleton[1].xzx_max",
     "contains NaN", None),
    ("min-above-max", entry(1, "xzx_min", 1, 50.0), "skeleton[1].xzx_min",
     "[-90.0, 50.0, 0.0] exceeds xzx_max [90.0, 45.0, 0.0]", None),
    ("weight-below-minus-one", setter(4, "weight_index", -3), "skeleton[4].weight_index",
     "-3 is not -1 or a column of W", None),
    ("weight-beyond-W", setter(5, "weight_index", 5), "skeleton[5].weight_index",
     "5 is not -1 or a column of W (W has 5 columns)", 5),
    ("not-a-bone", lambda skeleton: skeleton.__setitem__(3, {"parent_index": 0}),
     "skeleton[3]", "expected a Bone, got dict", None),
    ("no-bones", lambda skeleton: skeleton.clear(), "skeleton",
     "the skeleton has no bones", None),
]


@pytest.mark.parametrize("edit, prefix, fragment, weight_columns",
                         [case[1:] for case in REJECTIONS], ids=[case[0] for case in REJECTIONS])
def test_validate_skeleton_rejects_naming_bone_and_field(edit, prefix, fragment,
                                                         weight_columns):
    skeleton = tree()
    edit(skeleton)
    with pytest.raises(RigError) as error:
        validate_skeleton(skeleton, weight_columns)
    assert isinstance(error.value, ValueError)
    message = str(error.value)
    assert message.startswith(prefix + ": "), message
    assert fragment in message


def test_messages_use_the_callers_prefix_and_field_names():
    skeleton = tree()
    skeleton[2].parent_index = 9
    with pytest.raises(RigError, match=r"^lamp\.json: bones\[2\]\.parent_id: 9 is not"):
        validate_skeleton(skeleton, where="lamp.json: bones", field_names=FILE_FIELD_NAMES)
    skeleton = tree()
    skeleton[1].weight_index = 7
    with pytest.raises(RigError, match=r"^lamp\.json: bones\[1\]\.weight_id: 7 is not"):
        validate_skeleton(skeleton, 5, where="lamp.json: bones", field_names=FILE_FIELD_NAMES)


# ---- topological_order and children ---------------------------------------------

@pytest.mark.parametrize("order", [list(range(6)), SHUFFLE, [5, 4, 3, 2, 1, 0]],
                         ids=["as-built", "shuffled", "reversed"])
def test_topological_order_puts_parents_first(order):
    skeleton = shuffled(tree(), order)
    result = topological_order(skeleton)
    assert sorted(result) == list(range(len(skeleton)))
    place = {bone: k for k, bone in enumerate(result)}
    for i, bone in enumerate(skeleton):
        if bone.parent_index != -1:
            assert place[bone.parent_index] < place[i]


@pytest.mark.parametrize("parent, fragment", [(6, "is not -1 or a bone index"),
                                              (2, "is on a cycle")], ids=["range", "cycle"])
def test_topological_order_rejects_a_bad_parent(parent, fragment):
    skeleton = tree()
    skeleton[1].parent_index = parent
    with pytest.raises(RigError, match=r"^skeleton\[1\]\.parent_index: .*" + fragment):
        topological_order(skeleton)


@pytest.mark.parametrize("order", [list(range(6)), SHUFFLE], ids=["as-built", "shuffled"])
def test_children_is_the_inverse_of_the_parent_pointers(order):
    skeleton = shuffled(tree(), order)
    kids = children(skeleton)
    assert len(kids) == len(skeleton)
    for i, bone in enumerate(skeleton):
        for k in kids[i]:
            assert skeleton[k].parent_index == i
        if bone.parent_index != -1:
            assert kids[bone.parent_index].count(i) == 1
    assert sorted(k for ks in kids for k in ks) == [
        i for i, bone in enumerate(skeleton) if bone.parent_index != -1]
    assert all(ks == sorted(ks) for ks in kids)


def test_children_of_the_tree():
    assert children(tree()) == [[1, 3], [2], [], [4, 5], [], []]


@pytest.mark.course_data
@pytest.mark.parametrize("name", ["robot-arm", "ikea-lamp", "chimpanzee-hand"])
def test_course_skeletons_are_valid_in_any_order(course_data, name):
    from kinlib import read_rig

    skeleton = read_rig(course_data / f"{name}.json", weights="optional").skeleton
    order = np.random.default_rng(0).permutation(len(skeleton)).tolist()
    validate_skeleton(shuffled(skeleton, order))
    assert len(topological_order(shuffled(skeleton, order))) == len(skeleton)


# ---- the data model: Bone and Rig ------------------------------------------------

def test_bone_defaults():
    bone = Bone()
    assert (bone.parent_index, bone.weight_index, bone.length) == (-1, -1, 0.0)
    np.testing.assert_array_equal(bone.rest_T, np.eye(4))
    np.testing.assert_array_equal(bone.xzx, [0, 0, 0])
    np.testing.assert_array_equal(bone.xzx_min, [-np.inf] * 3)
    np.testing.assert_array_equal(bone.xzx_max, [np.inf] * 3)


def test_bone_converts_its_fields():
    bone = Bone(np.int64(2), 3.0, [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
                1, xzx=(1, 2, 3))
    assert type(bone.parent_index) is int and type(bone.weight_index) is int
    assert bone.rest_T.dtype == np.float64 and bone.rest_T.shape == (4, 4)
    assert type(bone.length) is float
    assert bone.xzx.dtype == np.float64 and bone.xzx.shape == (3,)


@pytest.mark.parametrize("field", ["parent_index", "weight_index"])
def test_bone_refuses_a_fractional_index(field):
    with pytest.raises(RigError, match=f"Bone.{field}: expected an integer, got 1.5"):
        Bone(**{field: 1.5})


def test_bone_copy_is_equal_and_shares_no_array():
    bone = tree()[2]
    copy = bone.copy()
    assert copy == bone and copy is not bone
    for name in ("rest_T", "xzx", "xzx_min", "xzx_max"):
        assert not np.shares_memory(getattr(copy, name), getattr(bone, name))


@pytest.mark.parametrize("field, value", [
    ("parent_index", 0), ("weight_index", 7), ("length", 0.51), ("rest_T", np.eye(4)),
    ("xzx", np.array([10.0, 20.0, 31.0])), ("xzx_min", np.zeros(3)), ("xzx_max", np.ones(3)),
])
def test_bones_differing_in_one_field_are_not_equal(field, value):
    bone = tree()[2]
    other = bone.copy()
    setattr(other, field, value)
    assert other != bone


def test_rig_defaults_one_empty_animation_per_bone_and_int_ik():
    rig = Rig(V=np.zeros((3, 3)), F=np.array([[0, 1, 2]]), skeleton=tree(), ik_constraints=4)
    assert rig.fk_anim == [[] for _ in range(6)]
    assert rig.ik_constraints.dtype == np.int64 and rig.ik_constraints.tolist() == [4]
    assert rig.duration == 0.0
    rig.fk_anim[2] = [(0.0, np.zeros(3)), (2.5, np.ones(3))]
    assert rig.duration == 2.5
