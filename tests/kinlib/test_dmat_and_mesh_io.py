"""read_dmat / write_dmat (libigl's dense matrices) and read_mesh / write_mesh."""
import numpy as np
import pytest

from kinlib import RigError, read_dmat, read_mesh, write_dmat, write_mesh

# Values that a sloppy text format would change: shortest repr, subnormal,
# extremes, the sign of zero, infinities.
AWKWARD = np.array([
    [0.1, 1e-300, -0.0, 5e-324],
    [1 / 3, -2.5e-17, 1.7976931348623157e308, -np.pi],
    [np.inf, -np.inf, 0.0, 123456789.123456789],
])


def bits(array):
    """The bit patterns of a float array (tells -0.0 from 0.0)."""
    return np.ascontiguousarray(array, dtype=np.float64).view(np.uint64)


# ---- DMAT -------------------------------------------------------------------------

@pytest.mark.parametrize("binary", [False, True], ids=["ascii", "binary"])
def test_dmat_round_trip_is_bit_exact(tmp_path, binary):
    rng = np.random.default_rng(1)
    for M in (AWKWARD, rng.normal(size=(7, 5)) * 10.0 ** rng.integers(-20, 20, (7, 5))):
        write_dmat(tmp_path / "m.dmat", M, binary=binary)
        back = read_dmat(tmp_path / "m.dmat")
        assert back.dtype == np.float64 and back.shape == M.shape
        assert back.flags.c_contiguous and back.flags.writeable
        np.testing.assert_array_equal(bits(back), bits(M))


@pytest.mark.parametrize("binary", [False, True], ids=["ascii", "binary"])
def test_dmat_round_trip_keeps_nan(tmp_path, binary):
    M = np.array([[1.0, np.nan]])
    write_dmat(tmp_path / "m.dmat", M, binary=binary)
    back = read_dmat(tmp_path / "m.dmat")
    assert back[0, 0] == 1.0 and np.isnan(back[0, 1])


# The 2x3 matrix [[1, 2, 3], [4, 5, 6]]: header "cols rows", values column by column.
TINY = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
TINY_ASCII = "3 2\n1\n4\n2\n5\n3\n6\n"
TINY_BINARY = b"0 0\n3 2\n" + np.array([1, 4, 2, 5, 3, 6], dtype="<f8").tobytes()


def test_dmat_ascii_layout_is_column_major(tmp_path):
    (tmp_path / "hand.dmat").write_text(TINY_ASCII)
    np.testing.assert_array_equal(read_dmat(tmp_path / "hand.dmat"), TINY)
    write_dmat(tmp_path / "ours.dmat", TINY)
    assert (tmp_path / "ours.dmat").read_text() == "3 2\n1.0\n4.0\n2.0\n5.0\n3.0\n6.0\n"


def test_dmat_binary_layout_is_column_major(tmp_path):
    (tmp_path / "hand.dmat").write_bytes(TINY_BINARY)
    np.testing.assert_array_equal(read_dmat(tmp_path / "hand.dmat"), TINY)
    write_dmat(tmp_path / "ours.dmat", TINY, binary=True)
    assert (tmp_path / "ours.dmat").read_bytes() == TINY_BINARY


def test_dmat_ascii_accepts_windows_line_ends_and_libigl_digits(tmp_path):
    (tmp_path / "m.dmat").write_bytes(b"2 1\r\n0.10000000000000001\r\n-1e-300\r\n")
    np.testing.assert_array_equal(read_dmat(tmp_path / "m.dmat"), [[0.1, -1e-300]])


@pytest.mark.course_data
@pytest.mark.parametrize("name, shape", [("robot-arm", (4646, 6)), ("ikea-lamp", (12440, 5))])
def test_course_weights_rows_sum_to_one(course_data, name, shape):
    W = read_dmat(course_data / f"{name}.dmat")
    assert W.shape == shape
    assert np.all(W >= 0)
    np.testing.assert_allclose(W.sum(axis=1), 1.0, rtol=0, atol=1e-12)


BAD_DMATS = {
    "truncated-binary": (TINY_BINARY[:-3], "expected 48 bytes of float64 for 2x3, got 45"),
    "binary-too-long": (TINY_BINARY + b"\0" * 8, "expected 48 bytes of float64 for 2x3, got 56"),
    "too-few-values": (b"3 2\n1\n4\n2\n5\n3\n", "header says 2x3 = 6 values, found 5"),
    "too-many-values": (b"3 2\n1\n4\n2\n5\n3\n6\n7\n", "header says 2x3 = 6 values, found 7"),
    "not-numbers": (b"3 2\n1\n4\n2\n5\n3\nsix\n", "values: not all numbers"),
    "header-one-number": (b"6\n1\n4\n2\n5\n3\n6\n", "header: expected a line 'cols rows'"),
    "header-negative": (b"-3 2\n1\n", "header: expected a line 'cols rows'"),
    "empty-file": (b"", "header: expected a line 'cols rows'"),
}


@pytest.mark.parametrize("content, fragment", BAD_DMATS.values(), ids=BAD_DMATS.keys())
def test_bad_dmat_is_a_rig_error_naming_the_file(tmp_path, content, fragment):
    (tmp_path / "bad.dmat").write_bytes(content)
    with pytest.raises(RigError) as error:
        read_dmat(tmp_path / "bad.dmat")
    assert str(error.value).startswith("bad.dmat: ")
    assert fragment in str(error.value)


def test_missing_dmat_is_a_rig_error(tmp_path):
    with pytest.raises(RigError, match=r"^gone\.dmat: cannot read"):
        read_dmat(tmp_path / "gone.dmat")


# ---- meshes ---------------------------------------------------------------------

MESH_FORMATS = {"ply-binary": ("m.ply", True), "ply-ascii": ("m.ply", False),
                "obj": ("m.obj", True), "off": ("m.off", True)}


def random_mesh(seed=2):
    rng = np.random.default_rng(seed)
    V = rng.normal(size=(20, 3))
    V[0] = [0.1, -0.0, 1e-300]
    F = rng.permuted(np.tile(np.arange(20), (12, 1)), axis=1)[:, :3]  # any order
    return V, F


@pytest.mark.parametrize("mesh", MESH_FORMATS)
def test_mesh_round_trip_is_exact(tmp_path, mesh):
    name, binary = MESH_FORMATS[mesh]
    V, F = random_mesh()
    write_mesh(tmp_path / name, V, F, binary=binary)
    V2, F2 = read_mesh(tmp_path / name)
    assert V2.dtype == np.float64 and V2.shape == V.shape
    assert F2.dtype == np.int64 and F2.shape == F.shape
    np.testing.assert_array_equal(bits(V2), bits(V))
    np.testing.assert_array_equal(F2, F)


@pytest.mark.parametrize("mesh", MESH_FORMATS)
def test_writing_a_mesh_twice_gives_the_same_bytes(tmp_path, mesh):
    name, binary = MESH_FORMATS[mesh]
    V, F = random_mesh()
    write_mesh(tmp_path / name, V, F, binary=binary)
    first = (tmp_path / name).read_bytes()
    write_mesh(tmp_path / name, V, F, binary=binary)
    assert (tmp_path / name).read_bytes() == first
    assert b"Created by meshio" not in first  # no time stamp


def test_binary_ply_is_binary_and_ascii_ply_is_text(tmp_path):
    V, F = random_mesh()
    write_mesh(tmp_path / "b.ply", V, F)
    write_mesh(tmp_path / "a.ply", V, F, binary=False)
    assert b"format binary_" in (tmp_path / "b.ply").read_bytes()[:100]
    assert b"format ascii 1.0" in (tmp_path / "a.ply").read_bytes()[:100]


PLY_HEADER = ("ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\n"
              "property double y\nproperty double z\nelement face {faces}\n"
              "property list uchar int vertex_indices\nend_header\n"
              "0 0 0\n1 0 0\n1 1 0\n0 1 0\n")
OBJ_VERTICES = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"

BAD_MESHES = {
    "ply-quad": ("bad.ply", PLY_HEADER.format(faces=1) + "4 0 1 2 3\n",
                 "faces: only triangles are supported, found quad"),
    "ply-triangle-and-quad": ("bad.ply", PLY_HEADER.format(faces=2) + "3 0 1 2\n4 0 1 2 3\n",
                              "faces: only triangles are supported, found quad"),
    "obj-quad": ("bad.obj", OBJ_VERTICES + "f 1 2 3 4\n",
                 "faces: only triangles are supported, found quad"),
    "ply-index-too-big": ("bad.ply", PLY_HEADER.format(faces=2) + "3 0 1 2\n3 0 2 4\n",
                          "faces[1]: vertex index out of range 0..3: [0, 2, 4]"),
    "ply-index-negative": ("bad.ply", PLY_HEADER.format(faces=1) + "3 0 -1 2\n",
                           "faces[0]: vertex index out of range 0..3: [0, -1, 2]"),
    "obj-index-too-big": ("bad.obj", OBJ_VERTICES + "f 1 2 3\nf 1 3 5\n",
                          "faces[1]: vertex index out of range 0..3: [0, 2, 4]"),
    "ply-vertex-NaN": ("bad.ply", PLY_HEADER.format(faces=1).replace("1 1 0", "1 nan 0")
                       + "3 0 1 2\n", "vertices: contain NaN or infinity"),
    "ply-truncated": ("bad.ply", PLY_HEADER.format(faces=1)[:-10], "cannot read as ply"),
    "unknown-format": ("bad.xyz", "0 0 0\n", "unknown mesh format '.xyz'"),
    "stl-is-not-offered": ("bad.stl", "solid\nendsolid\n", "unknown mesh format '.stl'"),
}


@pytest.mark.parametrize("name, content, fragment", BAD_MESHES.values(), ids=BAD_MESHES.keys())
def test_bad_mesh_is_a_rig_error_naming_the_file(tmp_path, name, content, fragment):
    (tmp_path / name).write_text(content)
    with pytest.raises(RigError) as error:
        read_mesh(tmp_path / name)
    assert isinstance(error.value, ValueError)
    assert str(error.value).startswith(f"{name}: ")
    assert fragment in str(error.value)


def test_missing_mesh_is_a_rig_error(tmp_path):
    with pytest.raises(RigError, match=r"^gone\.ply: cannot read mesh file: not found"):
        read_mesh(tmp_path / "gone.ply")


def test_writing_an_unknown_format_is_a_rig_error(tmp_path):
    V, F = random_mesh()
    with pytest.raises(RigError, match="unknown mesh format"):
        write_mesh(tmp_path / "m.stl", V, F)
    assert not (tmp_path / "m.stl").exists()
