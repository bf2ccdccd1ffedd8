"""read_mesh / write_mesh: triangle meshes through meshio (PLY, OBJ, ...)."""
from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from .rig_error import RigError, file_label, open_regular_file

# Formats we promise; meshio reads more, but these are the ones tested.
# Not STL: it stores every triangle's corners separately (and binary STL in
# single precision), so the vertex numbering that W refers to is lost.
MESH_FORMATS = {".ply": "ply", ".obj": "obj", ".off": "off"}
# Largest mesh file read_mesh reads (the course's meshes are < 1 MB).
MAX_MESH_BYTES = 256 * 2**20


def _format(path: Path) -> str:
    try:
        return MESH_FORMATS[path.suffix.lower()]
    except KeyError:
        raise RigError(f"{path.name}: unknown mesh format {path.suffix!r}; "
                       f"use one of {', '.join(MESH_FORMATS)}") from None


def read_mesh(path):
    """Read a triangle mesh. Returns ``V (n, 3) float64`` and ``F (f, 3) int64``.

    Only regular files of at most ``MAX_MESH_BYTES`` are read (see
    ``kinlib.rig_error.open_regular_file``). meshio is given the open file,
    not the path: on a path it prints and calls ``sys.exit(1)`` when it
    cannot read the file; any error it raises becomes a RigError naming the mesh.
    """
    import meshio

    path = Path(path)
    name = file_label(path)
    file_format = _format(path)
    with open_regular_file(path, MAX_MESH_BYTES, "mesh file") as file:
        try:
            if file_format == "ply":
                mesh = meshio.read(file, file_format=file_format)
            else:   # meshio reads OBJ and OFF from text files
                with io.TextIOWrapper(file, encoding="utf-8") as text:
                    mesh = meshio.read(text, file_format=file_format)
        except (Exception, SystemExit) as error:  # meshio raises many kinds of errors
            message = str(error) or type(error).__name__
            raise RigError(f"{name}: cannot read as {file_format}: {_cut(message)}") from None
    try:
        V = np.asarray(mesh.points, dtype=float)
    except (TypeError, ValueError) as error:
        raise RigError(f"{name}: vertices: not numbers: {_cut(str(error))}") from None
    if V.ndim != 2 or V.shape[1] != 3:
        raise RigError(f"{name}: vertices: expected 3 coordinates each, "
                       f"got shape {V.shape}")
    blocks = [np.asarray(c.data) for c in mesh.cells if c.type == "triangle"]
    others = sorted({c.type for c in mesh.cells} - {"triangle"})
    if others:
        raise RigError(f"{name}: faces: only triangles are supported, "
                       f"found {', '.join(others)} (triangulate the mesh first)")
    F = np.concatenate(blocks).astype(np.int64) if blocks else np.zeros((0, 3), np.int64)
    if not np.all(np.isfinite(V)):
        raise RigError(f"{name}: vertices: contain NaN or infinity")
    bad = np.flatnonzero(np.any((F < 0) | (F >= len(V)), axis=1))
    if bad.size:
        raise RigError(f"{name}: faces[{bad[0]}]: vertex index out of range "
                       f"0..{len(V) - 1}: {F[bad[0]].tolist()}")
    return V, F


def _cut(text: str, limit: int = 300) -> str:
    return text if len(text) <= limit else text[:limit] + " ..."


def write_mesh(path, V, F, binary: bool = True):
    """Write a triangle mesh; PLY is binary float64 by default.

    ``binary`` only matters for PLY; OBJ and OFF are always text. Every
    format keeps the vertices exact to the last bit.
    """
    import meshio

    path = Path(path)
    file_format = _format(path)
    mesh = meshio.Mesh(np.asarray(V, dtype=float), [("triangle", np.asarray(F, dtype=np.int32))])
    kwargs = {"binary": binary} if file_format == "ply" else {}
    meshio.write(path, mesh, file_format=file_format, **kwargs)
    _drop_timestamp(path)


def _drop_timestamp(path: Path):
    """Remove meshio's "Created by meshio ..., <date>" header comment.

    Without it, writing the same mesh twice gives the same bytes, so the
    generated rigs in data/ are reproducible file for file.
    """
    data = path.read_bytes()
    start = data.find(b"Created by meshio")
    if 0 <= start < 200:
        line_start = data.rfind(b"\n", 0, start) + 1
        line_end = data.find(b"\n", start) + 1
        path.write_bytes(data[:line_start] + data[line_end:])
