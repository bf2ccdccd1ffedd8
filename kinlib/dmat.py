"""read_dmat / write_dmat: libigl's dense-matrix text and binary format.

Layout (as written by libigl): a first line ``cols rows``, then all values
column by column (column-major), one per line. The binary variant starts
with the fake header ``0 0``, then a real header line ``cols rows``, then
``rows * cols`` little-endian float64 values, column-major.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .rig_error import RigError


def read_dmat(path) -> np.ndarray:
    """Read a ``.dmat`` file (ASCII or binary) into a (rows, cols) float array."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise RigError(f"{path.name}: cannot read: {error.strerror}") from None

    def header(start):
        end = data.find(b"\n", start)
        words = data[start:end if end >= 0 else len(data)].split()
        if end < 0 or len(words) != 2 or not all(w.isdigit() for w in words):
            raise RigError(f"{path.name}: header: expected a line 'cols rows', "
                           f"got {data[start:start + 40]!r}")
        return int(words[0]), int(words[1]), end + 1

    cols, rows, body = header(0)
    if cols == 0 and rows == 0 and body < len(data):  # binary variant
        cols, rows, body = header(body)
        expected = rows * cols * 8
        if len(data) - body != expected:
            raise RigError(f"{path.name}: expected {expected} bytes of float64 "
                           f"for {rows}x{cols}, got {len(data) - body}")
        values = np.frombuffer(data, dtype="<f8", offset=body)
    else:
        try:
            values = np.array(data[body:].split(), dtype=float)
        except ValueError:
            raise RigError(f"{path.name}: values: not all numbers") from None
        if values.size != rows * cols:
            raise RigError(f"{path.name}: header says {rows}x{cols} = "
                           f"{rows * cols} values, found {values.size}")
    return values.reshape(cols, rows).T.copy()


def write_dmat(path, matrix, binary: bool = False):
    """Write a 2-D array as ``.dmat``; ASCII by default.

    ASCII values are written as Python's ``repr`` (the shortest text that
    reads back to the same float), so both variants are exact to the bit.
    """
    matrix = np.atleast_2d(np.asarray(matrix, dtype=float))
    rows, cols = matrix.shape
    with open(path, "wb") as file:
        if binary:
            file.write(f"0 0\n{cols} {rows}\n".encode())
            file.write(matrix.T.astype("<f8").tobytes())
        else:
            file.write(f"{cols} {rows}\n".encode())
            file.write("".join(f"{value!r}\n" for value in matrix.T.ravel().tolist()).encode())
