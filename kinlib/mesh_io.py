"""read_mesh / write_mesh: triangle meshes through meshio (PLY, OBJ, ...)."""
from __future__ import annotations

import io
import os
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
    The file is wrapped so that meshio cannot loop for ever at its end
    (``_StopsAtTheEnd``).
    """
    import meshio

    path = Path(path)
    name = file_label(path)
    file_format = _format(path)
    with open_regular_file(path, MAX_MESH_BYTES, "mesh file") as file:
        try:
            if file_format == "ply":
                mesh = meshio.read(_StopsAtTheEnd(file), file_format=file_format)
            else:   # meshio reads OBJ and OFF from text files
                with io.TextIOWrapper(file, encoding="utf-8") as text:
                    mesh = meshio.read(_StopsAtTheEnd(text), file_format=file_format)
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


class _StopsAtTheEnd:
    """A file for meshio that raises EOFError instead of reading on and on past its end.

    meshio's PLY header loop calls ``readline`` until it sees a line that
    is not empty, so a header cut short loops for ever at the end of the
    file, and its ASCII face loop reads as many lines as the header says
    (10**12 of them, say) whatever the file holds. A reader that is done
    asks at the end once or twice; past ``END_READS`` asks this raises.
    ``read(n)`` reads at most what is left (a header's vertex count must not
    make it allocate GBs first). All else is the wrapped file's.
    """
    END_READS = 3

    def __init__(self, file):
        self._file = file
        self._end_reads = 0

    def readline(self, *args):
        line = self._file.readline(*args)
        if not line:
            self._end_reads += 1
            if self._end_reads > self.END_READS:
                raise EOFError("the file ends before its header or its data does")
        return line

    def read(self, size=-1):
        if size is not None and size > 0 and isinstance(self._file, io.BufferedIOBase):
            # read(n) allocates n bytes before it reads
            left = os.fstat(self._file.fileno()).st_size - self._file.tell()
            size = min(size, max(left, 0) + 1)
        return self._file.read(size)

    def __iter__(self):
        return self

    def __next__(self):
        line = self.readline()
        if not line:
            raise StopIteration
        return line

    def __getattr__(self, name):
        return getattr(self._file, name)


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
