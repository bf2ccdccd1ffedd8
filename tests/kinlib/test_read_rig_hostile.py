"""read_rig against hostile files, one test per way a file used to get past it.

Each was found from outside (issue 15): a RecursionError or a plain
ValueError that names nothing, meshio's sys.exit(1), reads of /dev/zero
until MemoryError, FIFOs that block for ever, an O(m·depth) validation, and
rigs accepted silently that make IK or skinning give inf, NaN or wrong
answers. Each must now be a RigError naming the file and the field. The
broad search is tests/kinlib/test_read_rig_fuzz.py; the IK solvers' own check of
their targets is at the end.
"""
import json
import math
import threading

import numpy as np
import pytest

from autograder.lab.solvers import MAX_TARGET, IKProblem, checked_targets, levenberg_marquardt
from kinlib import Bone, RigError, read_dmat, read_mesh, read_rig, validate_skeleton, write_dmat, write_rig
from kinlib.dmat import MAX_DMAT_BYTES
from kinlib.read_rig import MAX_RIG_FILE_BYTES
from kinlib.validate_skeleton import FILE_FIELD_NAMES
from test_read_rig import tiny_rig
from test_read_rig_fuzz import place_special


@pytest.fixture
def rig_file(tmp_path):
    """The tiny rig written to tmp_path (tiny.json, tiny.ply, tiny.dmat); the
    JSON in json.dumps's spacing (``"key": value, ...``) for the text edits."""
    write_rig(tmp_path / "tiny.json", tiny_rig())
    edit_json(tmp_path / "tiny.json", lambda doc: None)
    return tmp_path / "tiny.json"


def edit_json(path, edit):
    doc = json.loads(path.read_text())
    edit(doc)
    path.write_text(json.dumps(doc))


def refused(path, fragment, **kwargs):
    """read_rig(path) raises a RigError that starts with the file's name and holds ``fragment``."""
    with pytest.raises(RigError) as error:
        read_rig(path, **kwargs)
    message = str(error.value)
    assert message.startswith(f"{path.name}: "), message
    assert fragment in message, message
    return message


# ---- JSON the parser cannot take ---------------------------------------------------

@pytest.mark.parametrize("depth", [1000, 100_000])
def test_json_nested_too_deep_is_a_rig_error(rig_file, depth):
    rig_file.write_text("[" * depth + "]" * depth)
    refused(rig_file, "JSON nested too deep")


def test_json_nested_deep_inside_a_field_is_a_rig_error_naming_the_field(rig_file):
    # 900 deep parses (under the recursion limit); the message must not json.dumps it.
    nested = "[" * 900 + "]" * 900
    rig_file.write_text(rig_file.read_text().replace('"length": ', f'"length": {nested}, "x": ', 1))
    refused(rig_file, "bones[0].length: expected a number, got a list of 1 items")


@pytest.mark.parametrize("field, fragment", [
    ("parent_id", "bones[0].parent_id: expected a finite number"),
    ("length", "bones[0].length: expected a finite number"),
])
def test_an_integer_literal_of_thousands_of_digits_is_a_rig_error_naming_the_field(
        rig_file, field, fragment):
    text = rig_file.read_text()
    start = text.index(f'"{field}": ') + len(f'"{field}": ')
    end = min(text.index(",", start), text.index("}", start))
    rig_file.write_text(text[:start] + "9" * 5000 + text[end:])
    refused(rig_file, fragment)


def test_a_huge_integer_as_a_limit_means_no_limit_like_1e999(rig_file):
    text = rig_file.read_text().replace('"xzx_max": [90.0', '"xzx_max": [' + "9" * 5000, 1)
    assert text != rig_file.read_text()
    rig_file.write_text(text)
    assert read_rig(rig_file).skeleton[1].xzx_max[0] == math.inf


def test_a_duplicate_json_key_is_a_rig_error_naming_the_key(rig_file):
    rig_file.write_text(rig_file.read_text().replace('"bones": ', '"bones": [], "bones": ', 1))
    refused(rig_file, "duplicate key \"bones\"")


def test_a_duplicate_key_in_a_bone_is_a_rig_error_naming_the_bone_and_the_key(rig_file):
    text = rig_file.read_text()
    second = text.index('"length": ', text.index('"length": ') + 1)         # bones[1]'s
    rig_file.write_text(text[:second] + '"length": 7.0, ' + text[second:])
    refused(rig_file, 'bones[1]: duplicate key "length"')


def test_a_duplicate_key_deep_in_the_animation_is_a_rig_error_naming_where(rig_file):
    rig_file.write_text(rig_file.read_text().replace('"t": ', '"t": 0.5, "t": ', 1))
    refused(rig_file, 'fk_animation[0].keys[0]: duplicate key "t"')


@pytest.mark.parametrize("part", ["model", "weights"])
@pytest.mark.parametrize("weights", ["required", "optional"])
def test_a_nul_byte_in_a_file_name_is_a_rig_error_naming_the_file_and_the_field(rig_file, part, weights):
    # os.stat / open refuse such a name with a ValueError that names nothing
    edit_json(rig_file, lambda doc: doc[part].update(file="tiny\u0000.ply"))
    refused(rig_file, f"{part}.file: a file name cannot hold a NUL byte", weights=weights)


# ---- files that are not regular files, or too large -----------------------------------

SPECIAL = ["/dev/zero", "/dev/urandom", "fifo", "directory"]


def without_hanging(function, *args, **kwargs):
    """Call ``function`` in a thread; fail (instead of hanging the suite) if it
    has not returned by the time a thread blocked on a FIFO never would."""
    outcome = {}

    def run():
        try:
            outcome["value"] = function(*args, **kwargs)
        except BaseException as error:  # noqa: BLE001 - handed to the test
            outcome["error"] = error

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.join(120)   # generous: only a real hang (a blocking open of a FIFO) gets here
    assert not thread.is_alive(), f"{function.__name__} blocked (hangs on a FIFO?)"
    if "error" in outcome:
        raise outcome["error"]
    return outcome.get("value")


KIND_WORDS = {"/dev/zero": "a character device", "/dev/urandom": "a character device",
              "fifo": "a FIFO", "directory": "a directory"}


@pytest.mark.parametrize("kind", SPECIAL)
def test_a_rig_json_that_is_a_special_file_is_a_rig_error(rig_file, kind):
    place_special(rig_file, kind)
    with pytest.raises(RigError, match=rf"^tiny\.json: rig file is {KIND_WORDS[kind]}"):
        without_hanging(read_rig, rig_file)


def test_read_rig_of_the_root_folder_names_it():
    with pytest.raises(RigError, match=r"^/: rig file is a directory, not a regular file"):
        read_rig("/")


@pytest.mark.parametrize("kind", SPECIAL)
def test_a_mesh_that_is_a_special_file_is_a_rig_error(rig_file, kind):
    place_special(rig_file.with_suffix(".ply"), kind)
    with pytest.raises(RigError, match=rf"^tiny\.json: model\.file: tiny\.ply: mesh file is "
                                       rf"{KIND_WORDS[kind]}"):
        without_hanging(read_rig, rig_file)


@pytest.mark.parametrize("weights", ["required", "optional"])
@pytest.mark.parametrize("kind", SPECIAL)
def test_weights_that_are_a_special_file_are_a_rig_error_even_when_optional(rig_file, kind, weights):
    place_special(rig_file.with_suffix(".dmat"), kind)
    with pytest.raises(RigError, match=rf"^tiny\.json: weights\.file: tiny\.dmat: weights file "
                                       rf"is {KIND_WORDS[kind]}"):
        without_hanging(read_rig, rig_file, weights=weights)


def test_missing_weights_still_give_W_none_when_optional(rig_file):
    rig_file.with_suffix(".dmat").unlink()
    assert read_rig(rig_file, weights="optional").W is None


@pytest.mark.parametrize("name, limit", [("tiny.json", MAX_RIG_FILE_BYTES),
                                         ("tiny.dmat", MAX_DMAT_BYTES)])
def test_a_file_over_the_size_cap_is_refused_before_it_is_read(rig_file, name, limit):
    with open(rig_file.parent / name, "r+b") as file:   # sparse: no disk used
        file.truncate(limit + 1)
    refused(rig_file, f"has {limit + 1} bytes, more than the {limit}")


# ---- meshes meshio cannot read (it used to sys.exit(1)) ----------------------------------

PLY_HEADER = b"ply\nformat binary_little_endian 1.0\nelement vertex 8\n"


@pytest.mark.parametrize("content", [
    b"",                                    # empty
    b"ply\nformat ascii 1.0\n",             # header cut short
    PLY_HEADER,                             # truncated in the header
    b"plx\nformat ascii 1.0\nend_header\n",  # bad magic
    b"ply\nformat nonsense 1.0\nend_header\n",
], ids=["empty", "no-end-header", "truncated-header", "bad-magic", "bad-format"])
def test_an_unreadable_ply_is_a_rig_error_naming_the_mesh_not_an_exit(rig_file, content):
    rig_file.with_suffix(".ply").write_bytes(content)
    refused(rig_file, "model.file: tiny.ply: cannot read as ply")


def test_a_truncated_binary_ply_is_a_rig_error(rig_file):
    ply = rig_file.with_suffix(".ply")
    data = ply.read_bytes()
    ply.write_bytes(data[:len(data) - 7])
    refused(rig_file, "model.file: tiny.ply: ")


@pytest.mark.parametrize("suffix", [".obj", ".off"])
def test_text_meshes_still_read_from_the_open_file(tmp_path, suffix):
    write_rig(tmp_path / "tiny.json", tiny_rig(), mesh_format=suffix[1:])
    V, F = read_mesh(tmp_path / f"tiny{suffix}")
    np.testing.assert_array_equal(V, tiny_rig().V)
    np.testing.assert_array_equal(F, tiny_rig().F)


# ---- weights ---------------------------------------------------------------------------

def test_a_big_endian_binary_dmat_is_refused_saying_so(tmp_path):
    W = tiny_rig().W
    path = tmp_path / "w.dmat"
    path.write_bytes(f"0 0\n{W.shape[1]} {W.shape[0]}\n".encode() + W.T.astype(">f8").tobytes())
    with pytest.raises(RigError, match=r"^w\.dmat: .*big-endian"):
        read_dmat(path)


def test_a_little_endian_binary_dmat_still_reads_exactly(tmp_path):
    W = tiny_rig().W
    write_dmat(tmp_path / "w.dmat", W, binary=True)
    np.testing.assert_array_equal(read_dmat(tmp_path / "w.dmat"), W)


def test_a_header_of_thousands_of_digits_is_a_rig_error(tmp_path):
    (tmp_path / "w.dmat").write_bytes(b"9" * 5000 + b" 2\n1\n")
    with pytest.raises(RigError, match=r"^w\.dmat: header: expected a line 'cols rows'"):
        read_dmat(tmp_path / "w.dmat")


def test_negative_weights_are_a_rig_error_naming_the_entry(rig_file):
    W = tiny_rig().W
    W[5, 2] = -0.25
    write_dmat(rig_file.with_suffix(".dmat"), W)
    refused(rig_file, "weights.file: tiny.dmat: weights must be >= 0, got W[5, 2] = -0.25")


# ---- skeletons that used to be accepted ------------------------------------------------------

def test_a_duplicate_weight_id_is_a_rig_error(rig_file):
    edit_json(rig_file, lambda doc: doc["bones"][2].update(weight_id=1))
    refused(rig_file, "bones[2].weight_id: column 1 of W is already bone 1's")


@pytest.mark.parametrize("low, high, fragment", [
    (1e999, 1e999, "bones[1].xzx_min: a lower limit cannot be +infinity"),
    (-1e999, -1e999, "bones[1].xzx_max: an upper limit cannot be -infinity"),
])
def test_a_limit_that_is_infinite_on_the_wrong_side_is_a_rig_error(rig_file, low, high, fragment):
    # json.dumps writes 1e999 as Infinity, which Python's json reads back.
    edit_json(rig_file, lambda doc: doc["bones"][1].update(xzx_min=[low, 0, 0], xzx_max=[high, 0, 0]))
    refused(rig_file, fragment)


def test_no_limit_written_as_infinity_still_loads(rig_file):
    edit_json(rig_file, lambda doc: doc["bones"][1].update(xzx_min=[-1e999] * 3, xzx_max=[1e999] * 3))
    bone = read_rig(rig_file).skeleton[1]
    assert np.all(bone.xzx_min == -np.inf) and np.all(bone.xzx_max == np.inf)


def test_a_rest_angle_outside_its_limits_is_a_rig_error(rig_file):
    edit_json(rig_file, lambda doc: doc["bones"][2].update(xzx=[0, 45, 0]))
    refused(rig_file, "bones[2].xzx: [0.0, 45.0, 0.0] is outside the limits")


def test_write_rig_refuses_a_rest_angle_outside_its_limits(tmp_path):
    rig = tiny_rig()
    rig.skeleton[2].xzx = np.array([0.0, 45.0, 0.0])
    with pytest.raises(RigError, match=r"bones\[2\]\.xzx: .* outside the limits"):
        write_rig(tmp_path / "tiny.json", rig)
    assert list(tmp_path.iterdir()) == []


class CountingBone(Bone):
    """A Bone that counts how often its parent_index is read."""
    reads = 0

    def __getattribute__(self, name):
        if name == "parent_index":
            CountingBone.reads += 1
        return super().__getattribute__(name)


def test_validate_skeleton_reads_each_parent_a_bounded_number_of_times_on_a_long_chain():
    # Linear, not m * depth: a 10,000-bone chain took 30 s when every bone
    # walked up to the root. Counted, not timed (the machine is shared).
    m = 3000
    skeleton = [CountingBone(i - 1, -1, np.eye(4), 1.0) for i in range(m)]
    CountingBone.reads = 0
    validate_skeleton(skeleton)
    assert CountingBone.reads <= 10 * m, CountingBone.reads


def test_validate_skeleton_still_finds_a_cycle_below_a_long_chain():
    m = 2000
    skeleton = [Bone(i - 1, -1, np.eye(4), 1.0) for i in range(m)]
    skeleton += [Bone(m + 1, -1, np.eye(4), 1.0), Bone(m, -1, np.eye(4), 1.0), Bone(m, -1, np.eye(4), 1.0)]
    with pytest.raises(RigError, match=rf"^lamp: bones\[{m}\]\.parent_id: bone {m} is on a cycle"):
        validate_skeleton(skeleton, where="lamp: bones", field_names=FILE_FIELD_NAMES)


def test_course_rigs_still_load(course_data):
    for name, weights in (("robot-arm", "required"), ("ikea-lamp", "required"),
                          ("chimpanzee-hand", "optional")):
        rig = read_rig(course_data / f"{name}.json", weights=weights)
        assert len(rig.skeleton) > 0 and len(rig.V) > 0


# ---- IK targets ----------------------------------------------------------------------------

def chain_problem(targets):
    """Two unit bones along x, tip of bone 1 to ``targets``."""
    tail = np.eye(4)
    tail[0, 3] = 1.0
    return IKProblem([Bone(-1, -1, np.eye(4), 1.0), Bone(0, -1, tail, 1.0)], [1], targets)


@pytest.mark.parametrize("targets, fragment", [
    ([np.nan, 0, 0], "contains NaN or infinity"),
    ([np.inf, 0, 0], "contains NaN or infinity"),
    ([1e160, 0, 0], f"coordinates beyond ±{MAX_TARGET:g}"),
    ([1.0, 0.0], "expected shape (1, 3) or (3,) for 1 effector(s), got (2,)"),
    ([[1.0, 0, 0, 0]], "expected shape (1, 3) or (3,)"),
    ("far away", "expected numbers"),
])
def test_bad_ik_targets_are_a_value_error_naming_the_argument(targets, fragment, capfd):
    with pytest.raises(ValueError) as error:
        chain_problem(targets)
    assert str(error.value).startswith("IKProblem: targets: "), str(error.value)
    assert fragment in str(error.value)
    assert capfd.readouterr().err == ""   # no LAPACK noise


def test_good_targets_in_both_shapes_solve():
    run = levenberg_marquardt(chain_problem([[0.0, 2.0, 0.0]]), 50, np.zeros(6))
    assert run.energy < 1e-12
    np.testing.assert_array_equal(checked_targets([[1, 2, 3]], [4]), [1.0, 2.0, 3.0])


def test_exact_ik_checks_its_targets_too():
    from autograder.lab.exact_ik import solve_exact_ik

    problem = chain_problem([0.0, 2.0, 0.0])
    with pytest.raises(ValueError, match=r"^solve_exact_ik: targets: contains NaN"):
        solve_exact_ik(problem.skeleton, [1], [np.nan, 0, 0])
