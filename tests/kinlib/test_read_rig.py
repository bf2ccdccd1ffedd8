"""read_rig / write_rig: the course rigs load, rigs survive a round trip, and
bad rig files give a RigError that names the file and the field."""
import json
import math
import re
import shutil

import numpy as np
import pytest

from kinlib import Bone, Rig, RigError, read_rig, write_dmat, write_rig
from kinlib.write_rig import NO_LIMIT

COURSE_RIGS = ("robot-arm", "ikea-lamp", "chimpanzee-hand")


# ---- helpers ------------------------------------------------------------------

def rot_z(degrees, tail=(0.0, 0.0, 0.0)):
    """A rigid 4x4: rotation about z by ``degrees``, translation ``tail``."""
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:3, 3] = tail
    return T


def tiny_rig() -> Rig:
    """A hand-made rig: a strip of 6 triangles and a chain of 3 bones."""
    x = np.arange(4, dtype=float)
    V = np.array([[xi, y, 0.1 * xi] for xi in x for y in (0.0, 1.0)])  # 8 vertices
    F = np.array([[2 * i, 2 * i + 2, 2 * i + 1] for i in range(3)]
                 + [[2 * i + 1, 2 * i + 2, 2 * i + 3] for i in range(3)])
    W = np.zeros((8, 3))
    W[:, 0] = [1.0, 1.0, 0.5, 0.5, 0.0, 0.0, 0.0, 0.0]
    W[:, 1] = [0.0, 0.0, 0.5, 0.5, 0.9, 0.9, 0.3, 0.3]
    W[:, 2] = 1.0 - W[:, 0] - W[:, 1]
    skeleton = [
        Bone(-1, 0, rot_z(0), 1.0, xzx_min=[0, 0, 0], xzx_max=[0, 0, 0]),
        Bone(0, 1, rot_z(0, (1, 0, 0)), 1.0, xzx_min=[-90, -45, 0], xzx_max=[90, 45, 0]),
        Bone(1, 2, rot_z(30, (2, 0, 0)), 0.5, xzx=[0, 10, 0],
             xzx_min=[0, -30, 0], xzx_max=[0, 30, 0]),
    ]
    keys = [(0.0, np.zeros(3)), (0.5, np.array([0.0, 20.0, 0.0])), (1.0, np.zeros(3))]
    fk_anim = [[], keys, []]
    return Rig(V=V, F=F, skeleton=skeleton, W=W, fk_anim=fk_anim, ik_constraints=[2],
               name="tiny")


def bits(array):
    """The bit patterns of a float array (tells -0.0 from 0.0)."""
    return np.ascontiguousarray(array, dtype=np.float64).view(np.uint64)


def assert_same_rig(got: Rig, want: Rig):
    assert got.V.dtype == np.float64 and got.V.shape == want.V.shape
    np.testing.assert_array_equal(bits(got.V), bits(want.V))
    assert got.F.dtype.kind == "i"
    np.testing.assert_array_equal(got.F, want.F)
    if want.W is None:
        assert got.W is None
    else:
        assert got.W.shape == want.W.shape
        np.testing.assert_array_equal(bits(got.W), bits(want.W))
    assert got.skeleton == want.skeleton
    assert len(got.fk_anim) == len(want.fk_anim)
    for got_keys, want_keys in zip(got.fk_anim, want.fk_anim):
        assert [t for t, _ in got_keys] == [t for t, _ in want_keys]
        for (_, got_xzx), (_, want_xzx) in zip(got_keys, want_keys):
            np.testing.assert_array_equal(got_xzx, want_xzx)
    np.testing.assert_array_equal(got.ik_constraints, want.ik_constraints)


@pytest.fixture(scope="module")
def course_rigs(course_data):
    """The course rigs, read once (the hand without its missing weights)."""
    return {name: read_rig(course_data / f"{name}.json", weights="optional")
            for name in COURSE_RIGS}


# ---- the course rigs load ----------------------------------------------------

@pytest.mark.course_data
def test_robot_arm_loads(course_rigs):
    rig = course_rigs["robot-arm"]
    assert len(rig.skeleton) == 7
    assert rig.W.shape == (4646, 6)
    assert rig.V.shape == (4646, 3)
    assert [b for b, keys in enumerate(rig.fk_anim) if keys] == [2, 3, 4, 5, 6]
    assert rig.name == "robot-arm"


@pytest.mark.course_data
def test_ikea_lamp_loads_with_ik_constraints_from_a_single_int(course_data, course_rigs):
    assert json.loads((course_data / "ikea-lamp.json").read_text())["ik_constraints"] == 4
    rig = course_rigs["ikea-lamp"]
    assert len(rig.skeleton) == 5
    assert rig.ik_constraints.tolist() == [4]
    assert rig.ik_constraints.dtype == np.int64
    assert rig.W.shape == (len(rig.V), 5)


@pytest.mark.course_data
def test_chimpanzee_hand_loads_without_weights_when_optional(course_rigs):
    rig = course_rigs["chimpanzee-hand"]
    assert rig.W is None
    assert isinstance(rig.ik_constraints, np.ndarray)
    assert len(rig.ik_constraints) == 5


@pytest.mark.course_data
def test_chimpanzee_hand_without_weights_is_a_rig_error_naming_the_dmat(course_data):
    with pytest.raises(RigError) as error:
        read_rig(course_data / "chimpanzee-hand.json")
    message = str(error.value)
    assert message.startswith("chimpanzee-hand.json: weights.file: ")
    assert "chimpanzee-hand.dmat" in message
    assert "weights='optional'" in message  # tells the student what to do


@pytest.mark.course_data
@pytest.mark.parametrize("name", COURSE_RIGS)
def test_course_rig_arrays_have_the_documented_types(course_rigs, name):
    rig = course_rigs[name]
    assert rig.V.dtype == np.float64 and rig.V.ndim == 2 and rig.V.shape[1] == 3
    assert rig.F.dtype.kind == "i" and rig.F.ndim == 2 and rig.F.shape[1] == 3
    assert 0 <= rig.F.min() and rig.F.max() < len(rig.V)
    assert all(isinstance(bone, Bone) for bone in rig.skeleton)


@pytest.mark.course_data
@pytest.mark.parametrize("name", COURSE_RIGS)
def test_course_rig_fk_anim_is_one_list_per_bone_sorted_by_time(course_rigs, name):
    rig = course_rigs[name]
    assert len(rig.fk_anim) == len(rig.skeleton)
    for keys in rig.fk_anim:
        times = [t for t, _ in keys]
        assert times == sorted(times) and len(set(times)) == len(times)
        for t, xzx in keys:
            assert isinstance(t, float)
            assert isinstance(xzx, np.ndarray) and xzx.shape == (3,)


def test_keys_out_of_order_in_the_file_are_sorted_by_time(tmp_path):
    path = tmp_path / "tiny.json"
    write_rig(path, tiny_rig())
    doc = json.loads(path.read_text())
    doc["fk_animation"][0]["keys"].reverse()
    path.write_text(json.dumps(doc))
    assert [t for t, _ in read_rig(path).fk_anim[1]] == [0.0, 0.5, 1.0]


def test_weights_mode_must_be_required_or_optional(tmp_path):
    write_rig(tmp_path / "tiny.json", tiny_rig())
    with pytest.raises(ValueError, match="weights must be one of"):
        read_rig(tmp_path / "tiny.json", weights="sometimes")


def test_a_rig_without_a_weights_entry_has_W_none(tmp_path):
    rig = tiny_rig()
    rig.W = None
    write_rig(tmp_path / "tiny.json", rig)
    assert not (tmp_path / "tiny.dmat").exists()
    assert read_rig(tmp_path / "tiny.json").W is None


def test_a_byte_order_mark_before_the_json_is_accepted(tmp_path):
    path = tmp_path / "tiny.json"
    write_rig(path, tiny_rig())
    path.write_bytes(b"\xef\xbb\xbf" + path.read_bytes())  # as Windows Notepad saves
    assert len(read_rig(path).skeleton) == 3


# ---- round trip: write_rig then read_rig gives the same rig -------------------

MESH_FORMATS = {"ply-binary": ("ply", True), "ply-ascii": ("ply", False),
                "obj": ("obj", True)}


@pytest.mark.course_data
@pytest.mark.parametrize("mesh", MESH_FORMATS)
@pytest.mark.parametrize("name", ["robot-arm", "ikea-lamp"])
def test_course_rig_round_trip_is_exact(course_rigs, tmp_path, name, mesh):
    mesh_format, binary = MESH_FORMATS[mesh]
    rig = course_rigs[name]
    written = write_rig(tmp_path / f"{name}.json", rig, mesh_format=mesh_format,
                        binary=binary)
    assert sorted(p.name for p in written) == sorted(
        [f"{name}.json", f"{name}.{mesh_format}", f"{name}.dmat"])
    assert_same_rig(read_rig(tmp_path / f"{name}.json"), rig)


@pytest.mark.parametrize("mesh", MESH_FORMATS)
def test_tiny_rig_round_trip_is_exact(tmp_path, mesh):
    mesh_format, binary = MESH_FORMATS[mesh]
    rig = tiny_rig()
    rig.V[0, 0] = -0.0  # the sign of zero survives too
    rig.V[1] = [0.1, 1e-300, 1 / 3]
    write_rig(tmp_path / "tiny.json", rig, mesh_format=mesh_format, binary=binary)
    assert_same_rig(read_rig(tmp_path / "tiny.json"), rig)


@pytest.mark.parametrize("mesh", MESH_FORMATS)
def test_writing_the_same_rig_twice_gives_byte_identical_files(tmp_path, mesh):
    mesh_format, binary = MESH_FORMATS[mesh]
    first, second = tmp_path / "first", tmp_path / "second"
    first.mkdir()
    second.mkdir()
    files = write_rig(first / "tiny.json", tiny_rig(), mesh_format, binary)
    write_rig(second / "tiny.json", tiny_rig(), mesh_format, binary)
    for file in files:
        assert file.read_bytes() == (second / file.name).read_bytes(), file.name


@pytest.mark.course_data
def test_writing_a_course_rig_twice_gives_byte_identical_files(course_rigs, tmp_path):
    path = tmp_path / "robot-arm.json"
    files = write_rig(path, course_rigs["robot-arm"])
    before = {file.name: file.read_bytes() for file in files}
    write_rig(path, course_rigs["robot-arm"])  # over the same files
    assert before == {file.name: file.read_bytes() for file in files}


def test_infinite_limits_are_written_as_plus_minus_1e10(tmp_path):
    rig = tiny_rig()
    rig.skeleton[0] = Bone(-1, 0, np.eye(4), 1.0)  # default limits: -inf / +inf
    rig.skeleton[1].xzx_min[1] = -np.inf
    write_rig(tmp_path / "tiny.json", rig)
    bones = json.loads((tmp_path / "tiny.json").read_text())["bones"]
    assert NO_LIMIT == 1e10
    assert bones[0]["xzx_min"] == [-1e10] * 3 and bones[0]["xzx_max"] == [1e10] * 3
    assert bones[1]["xzx_min"] == [-90, -1e10, 0]
    # The documented convention: the course's "no limit" is read back as ±1e10.
    back = read_rig(tmp_path / "tiny.json").skeleton
    np.testing.assert_array_equal(back[0].xzx_min, [-1e10] * 3)
    np.testing.assert_array_equal(back[0].xzx_max, [1e10] * 3)


@pytest.mark.parametrize("break_rig, fragment", [
    pytest.param(lambda rig: setattr(rig.skeleton[1], "parent_index", 2),
                 "tiny.json: bones[1].parent_id: bone 1 is on a cycle", id="cycle"),
    pytest.param(lambda rig: setattr(rig, "W", rig.W[:-1]),
                 "tiny.json: weights: W has 7 rows but V has 8 vertices", id="W-rows"),
    pytest.param(lambda rig: rig.fk_anim[1][1][1].__setitem__(0, np.nan),
                 "tiny.json: fk_animation: a key holds NaN", id="NaN-key"),
])
def test_write_rig_refuses_a_rig_read_rig_would_reject(tmp_path, break_rig, fragment):
    rig = tiny_rig()
    break_rig(rig)
    with pytest.raises(RigError, match=re.escape(fragment)):
        write_rig(tmp_path / "tiny.json", rig)
    assert list(tmp_path.iterdir()) == []  # nothing half-written


# ---- bad rig files -------------------------------------------------------------
# Each case edits a freshly written tiny rig in tmp_path; the message must start
# with the rig file's name and contain the given fragment, which names the field.

def _walk(doc, field):
    """The container holding ``field`` (e.g. "bones[1].rest_T[0]") and its last key."""
    keys = [int(k) if k.isdigit() else k for k in re.findall(r"[^.\[\]]+", field)]
    for key in keys[:-1]:
        doc = doc[key]
    return doc, keys[-1]


def put(field, value):
    """Edit: set ``field`` of the rig's JSON to ``value``."""
    def edit(doc):
        container, key = _walk(doc, field)
        container[key] = value
    return edit


def drop(field):
    """Edit: delete ``field`` from the rig's JSON."""
    def edit(doc):
        container, key = _walk(doc, field)
        del container[key]
    return edit


def append(field, value):
    """Edit: append ``value`` to the list ``field`` of the rig's JSON."""
    def edit(doc):
        container, key = _walk(doc, field)
        container[key].append(value)
    return edit


def text(content):
    """Edit: replace the whole rig file by ``content``."""
    return content


def replace_file(name, write):
    """Edit: ``write(path)`` the file ``name`` beside the rig (None deletes it)."""
    return (name, write)


SCALED = rot_z(30, (1, 0, 0)) @ np.diag([2.0, 1, 1, 1])
SHEARED = rot_z(0, (1, 0, 0))
SHEARED[0, 1] = 0.5
REFLECTED = rot_z(30, (1, 0, 0)) @ np.diag([1.0, 1, -1, 1])
BAD_LAST_ROW = rot_z(30, (1, 0, 0))
BAD_LAST_ROW[3] = [0, 0, 0.5, 1]
QUAD_PLY = "\n".join(["ply", "format ascii 1.0", "element vertex 8", "property double x",
                      "property double y", "property double z", "element face 1",
                      "property list uchar int vertex_indices", "end_header"]
                     + ["0 0 0"] * 8 + ["4 0 1 3 2", ""])
OUT_OF_RANGE_PLY = QUAD_PLY.replace("4 0 1 3 2", "3 0 1 8")


def _write_tiny_dmat(edit_matrix=None, binary=False, cut=0, drop_last_line=False):
    """A writer of the tiny rig's weights, edited, or cut short by ``cut`` bytes."""
    def write(path):
        W = tiny_rig().W if edit_matrix is None else edit_matrix(tiny_rig().W)
        write_dmat(path, W, binary=binary)
        data = path.read_bytes()
        if drop_last_line:
            data = data.rstrip(b"\n").rsplit(b"\n", 1)[0] + b"\n"
        path.write_bytes(data[:len(data) - cut])
    return write


def _with_nan(W):
    W[3, 1] = np.nan
    return W


BAD_RIGS = [
    # the JSON itself
    ("invalid-json", text('{"model": {"file": "tiny.ply"},\n "bones": [,]}\n'),
     "invalid JSON at line 2 column 12"),
    ("top-level-not-an-object", text("[1, 2, 3]"), "expected a JSON object at the top level"),
    # missing keys
    ("missing-bones", drop("bones"), "missing key 'bones'"),
    ("missing-model", drop("model"), "missing key 'model'"),
    ("missing-model-file", drop("model.file"), "model: missing key 'file'"),
    ("missing-parent_id", drop("bones[1].parent_id"), "bones[1]: missing key 'parent_id'"),
    ("missing-weight_id", drop("bones[1].weight_id"), "bones[1]: missing key 'weight_id'"),
    ("missing-length", drop("bones[2].length"), "bones[2]: missing key 'length'"),
    ("missing-rest_T", drop("bones[0].rest_T"), "bones[0]: missing key 'rest_T'"),
    ("missing-key-time", drop("fk_animation[0].keys[1].t"),
     "fk_animation[0].keys[1]: missing key 't'"),
    ("missing-weights-file-key", put("weights", {}), "weights: missing key 'file'"),
    # wrong kinds and shapes
    ("bones-not-a-list", put("bones", {"0": {}}), "bones: expected a list, got dict"),
    ("bone-not-an-object", put("bones[1]", 3), "bones[1]: expected a JSON object, got int"),
    ("no-bones", put("bones", []), "bones: the skeleton has no bones"),
    ("rest_T-3-rows", drop("bones[1].rest_T[3]"),
     "bones[1].rest_T: expected 4 rows of 4 numbers, got 3"),
    ("rest_T-row-of-3", drop("bones[1].rest_T[2][3]"),
     "bones[1].rest_T[2]: expected 4 numbers, got 3"),
    ("rest_T-a-string", put("bones[1].rest_T", "identity"),
     "bones[1].rest_T: expected 4 rows of 4 numbers, got str"),
    ("xzx_min-2-numbers", put("bones[1].xzx_min", [0, 0]),
     "bones[1].xzx_min: expected 3 numbers, got 2"),
    ("length-a-string", put("bones[1].length", "0.5"),
     'bones[1].length: expected a number, got "0.5"'),
    ("rest_T-null", put("bones[1].rest_T[0][0]", None),
     "bones[1].rest_T[0][0]: expected a number, got null"),
    ("parent_id-boolean", put("bones[1].parent_id", True),
     "bones[1].parent_id: expected a number, got true"),
    ("parent_id-fraction", put("bones[1].parent_id", 0.5),
     "bones[1].parent_id: expected an integer, got 0.5"),
    ("length-Infinity", put("bones[1].length", math.inf),
     "bones[1].length: expected a finite number, got inf"),
    ("length-huge-integer", put("bones[1].length", 10 ** 400),
     "bones[1].length: expected a finite number, got inf"),
    # the tree of parents
    ("parent-out-of-range", put("bones[1].parent_id", 3),
     "bones[1].parent_id: 3 is not -1 or a bone index in 0..2"),
    ("parent-below-minus-one", put("bones[1].parent_id", -2),
     "bones[1].parent_id: -2 is not -1 or a bone index in 0..2"),
    ("own-parent", put("bones[2].parent_id", 2),
     "bones[2].parent_id: a bone cannot be its own parent"),
    ("cycle", put("bones[1].parent_id", 2), "bones[1].parent_id: bone 1 is on a cycle"),
    ("no-root", put("bones[0].parent_id", 2), "bones: no root: no bone has parent_id -1"),
    # rigid rest frames, lengths, limits
    ("rest_T-scaled", put("bones[1].rest_T", SCALED.tolist()),
     "bones[1].rest_T: rotation part is not orthonormal"),
    ("rest_T-sheared", put("bones[1].rest_T", SHEARED.tolist()),
     "bones[1].rest_T: rotation part is not orthonormal"),
    ("rest_T-reflected", put("bones[1].rest_T", REFLECTED.tolist()),
     "bones[1].rest_T: rotation part is a reflection"),
    ("rest_T-bad-last-row", put("bones[1].rest_T", BAD_LAST_ROW.tolist()),
     "bones[1].rest_T: last row must be 0 0 0 1"),
    ("rest_T-NaN", put("bones[1].rest_T[0][3]", math.nan),
     "bones[1].rest_T[0][3]: expected a number, got NaN"),
    ("length-negative", put("bones[1].length", -1),
     "bones[1].length: must be a finite number >= 0, got -1.0"),
    ("min-above-max", put("bones[1].xzx_min", [0, 50, 0]),
     "bones[1].xzx_min: [0.0, 50.0, 0.0] exceeds xzx_max [90.0, 45.0, 0.0]"),
    ("limit-NaN", put("bones[1].xzx_max[0]", math.nan),
     "bones[1].xzx_max[0]: expected a number, got NaN"),
    ("pose-angle-infinite", put("bones[2].xzx[1]", math.inf),
     "bones[2].xzx[1]: expected a finite number, got inf"),
    # weights
    ("weight_id-beyond-W", put("bones[1].weight_id", 3),
     "bones[1].weight_id: 3 is not -1 or a column of W (W has 3 columns)"),
    ("weight_id-below-minus-one", put("bones[1].weight_id", -2),
     "bones[1].weight_id: -2 is not -1 or a column of W"),
    ("W-rows-not-vertices", replace_file("tiny.dmat", _write_tiny_dmat(lambda W: W[:-1])),
     "weights.file: tiny.dmat: has 7 rows but tiny.ply has 8 vertices"),
    ("W-NaN", replace_file("tiny.dmat", _write_tiny_dmat(_with_nan)),
     "weights.file: tiny.dmat: contains NaN or infinity"),
    ("weights-missing", replace_file("tiny.dmat", None),
     "weights.file: tiny.dmat not found"),
    ("dmat-truncated-binary", replace_file("tiny.dmat", _write_tiny_dmat(binary=True, cut=5)),
     "weights.file: tiny.dmat: expected 192 bytes of float64 for 8x3, got 187"),
    ("dmat-wrong-count", replace_file("tiny.dmat", _write_tiny_dmat(drop_last_line=True)),
     "weights.file: tiny.dmat: header says 8x3 = 24 values, found 23"),
    ("dmat-bad-header", replace_file("tiny.dmat", lambda path: path.write_text("3\n1\n")),
     "weights.file: tiny.dmat: header: expected a line 'cols rows'"),
    # the mesh
    ("mesh-missing", replace_file("tiny.ply", None),
     "model.file: tiny.ply: cannot read mesh file: not found"),
    ("mesh-unknown-format", put("model.file", "tiny.xyz"),
     "model.file: tiny.xyz: unknown mesh format '.xyz'"),
    ("mesh-quads", replace_file("tiny.ply", lambda path: path.write_text(QUAD_PLY)),
     "model.file: tiny.ply: faces: only triangles are supported, found quad"),
    ("mesh-face-out-of-range",
     replace_file("tiny.ply", lambda path: path.write_text(OUT_OF_RANGE_PLY)),
     "model.file: tiny.ply: faces[0]: vertex index out of range 0..7: [0, 1, 8]"),
    # the animation and the IK constraints
    ("key-NaN", put("fk_animation[0].keys[1].xzx[1]", math.nan),
     "fk_animation[0].keys[1].xzx[1]: expected a number, got NaN"),
    ("key-time-NaN", put("fk_animation[0].keys[1].t", math.nan),
     "fk_animation[0].keys[1].t: expected a number, got NaN"),
    ("key-xzx-2-numbers", put("fk_animation[0].keys[0].xzx", [0, 0]),
     "fk_animation[0].keys[0].xzx: expected 3 numbers, got 2"),
    ("anim-bone_id-out-of-range", put("fk_animation[0].bone_id", 3),
     "fk_animation[0].bone_id: expected an integer in 0..2, got 3"),
    ("anim-duplicate-key-times", put("fk_animation[0].keys[2].t", 0.5),
     "fk_animation[0].keys: two keys at the same time t = 0.5"),
    ("anim-bone-animated-twice",
     append("fk_animation", {"bone_id": 1, "keys": [{"t": 0, "xzx": [0, 0, 0]}]}),
     "fk_animation[1].bone_id: bone 1 is animated twice"),
    ("anim-bone-animated-twice-first-empty",
     put("fk_animation", [{"bone_id": 2, "keys": []},
                          {"bone_id": 2, "keys": [{"t": 0, "xzx": [0, 0, 0]}]}]),
     "fk_animation[1].bone_id: bone 2 is animated twice"),
    ("ik-out-of-range", put("ik_constraints", [2, 3]),
     "ik_constraints[1]: expected an integer in 0..2, got 3"),
    ("ik-single-int-out-of-range", put("ik_constraints", 7),
     "ik_constraints: expected an integer in 0..2, got 7"),
    ("ik-boolean", put("ik_constraints", [True]),
     "ik_constraints[0]: expected a number, got true"),
]


@pytest.mark.parametrize("edit, fragment", [case[1:] for case in BAD_RIGS],
                         ids=[case[0] for case in BAD_RIGS])
def test_bad_rig_file_is_a_rig_error_naming_file_and_field(tmp_path, edit, fragment):
    path = tmp_path / "tiny.json"
    write_rig(path, tiny_rig())
    if isinstance(edit, str):  # text(...)
        path.write_text(edit)
    elif isinstance(edit, tuple):  # replace_file(...)
        name, write = edit
        (tmp_path / name).unlink()
        if write is not None:
            write(tmp_path / name)
    else:  # put(...) / drop(...) / append(...)
        doc = json.loads(path.read_text())
        edit(doc)
        path.write_text(json.dumps(doc))  # NaN / Infinity as JSON's common extension
    with pytest.raises(RigError) as error:
        read_rig(path)
    assert isinstance(error.value, ValueError)
    message = str(error.value)
    assert message.startswith("tiny.json: "), message
    assert fragment in message


def test_passing_the_mesh_instead_of_the_json_is_a_rig_error(tmp_path):
    write_rig(tmp_path / "tiny.json", tiny_rig())
    with pytest.raises(RigError, match=r"^tiny\.ply: not a JSON text file"):
        read_rig(tmp_path / "tiny.ply")


def test_a_missing_rig_file_is_a_rig_error(tmp_path):
    with pytest.raises(RigError, match=r"^nowhere\.json: cannot read rig file"):
        read_rig(tmp_path / "nowhere.json")


@pytest.mark.course_data
def test_bad_copy_of_the_lamp_names_the_lamp_file_and_field(course_data, tmp_path):
    for suffix in (".json", ".ply", ".dmat"):  # copyfile: not the read-only mode
        shutil.copyfile(course_data / f"ikea-lamp{suffix}", tmp_path / f"ikea-lamp{suffix}")
    path = tmp_path / "ikea-lamp.json"
    doc = json.loads(path.read_text())
    del doc["bones"][3]["rest_T"][2]
    path.write_text(json.dumps(doc))
    with pytest.raises(RigError) as error:
        read_rig(path)
    assert str(error.value) == ("ikea-lamp.json: bones[3].rest_T: expected 4 rows of "
                                "4 numbers, got 3")
