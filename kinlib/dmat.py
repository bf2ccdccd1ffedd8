"""read_dmat / write_dmat: libigl's dense-matrix text and binary format.

Layout (as written by libigl): a first line ``cols rows``, then all values
column by column (column-major), one per line. The binary variant starts
with the fake header ``0 0``, then a real header line ``cols rows``, then
``rows * cols`` little-endian float64 values, column-major. Header numbers
are ASCII digits, at most 12 of them.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from .rig_error import RigError, file_label, read_regular_file


# Largest .dmat read_dmat reads (the course's weights are < 1 MB; a mesh of a
# million vertices and 30 bones in binary is 240 MB).
MAX_DMAT_BYTES = 256 * 2**20
_HEADER = re.compile(rb"[0-9]{1,12} [0-9]{1,12}")   # "cols rows", ASCII digits only
_ASCII_CHUNK = 1 << 22                               # bytes parsed at a time (memory)


def read_dmat(path) -> np.ndarray:
    """Read a ``.dmat`` file (ASCII or binary) into a (rows, cols) float array.

    Only regular files of at most ``MAX_DMAT_BYTES`` are read. Binary values
    are little-endian float64 as libigl writes them; a file that reads as
    big-endian (the little-endian reading is denormal or non-finite garbage
    where the byte-swapped one is clean) is refused with a message that says so.

    Raises
    ------
    RigError
        Naming the file and what is wrong (header, size, values).
    """
    path = Path(path)
    name = file_label(path)
    data = read_regular_file(path, MAX_DMAT_BYTES, "weights file")

    def header(start):
        end = data.find(b"\n", start)
        line = data[start:end if end >= 0 else len(data)].strip()
        if end < 0 or not _HEADER.fullmatch(b" ".join(line.split())):
            raise RigError(f"{name}: header: expected a line 'cols rows', "
                           f"got {data[start:start + 40]!r}")
        cols, rows = (int(word) for word in line.split())
        return cols, rows, end + 1

    cols, rows, body = header(0)
    if cols == 0 and rows == 0 and body < len(data):  # binary variant
        cols, rows, body = header(body)
        expected = rows * cols * 8
        if len(data) - body != expected:
            raise RigError(f"{name}: expected {expected} bytes of float64 "
                           f"for {rows}x{cols}, got {len(data) - body}")
        values = np.frombuffer(data, dtype="<f8", offset=body)
        _refuse_big_endian(values, name)
    else:
        values = _ascii_values(data, body, rows, cols, name)
    return values.reshape(cols, rows).T.copy()


def _ascii_values(data: bytes, body: int, rows: int, cols: int, name: str) -> np.ndarray:
    """The ``rows * cols`` numbers of an ASCII body, parsed a few MB at a time
    (``bytes.split`` of a whole 256 MB file would make GBs of little objects)."""
    chunks, found, start = [], 0, body
    while start < len(data):
        end = data.find(b"\n", min(start + _ASCII_CHUNK, len(data)))
        end = len(data) if end < 0 else end + 1
        try:
            chunk = np.array(data[start:end].split(), dtype=float)
        except ValueError:
            raise RigError(f"{name}: values: not all numbers") from None
        found += chunk.size
        if found <= rows * cols:   # past that, only counted for the message
            chunks.append(chunk)
        start = end
    if found != rows * cols:
        raise RigError(f"{name}: header says {rows}x{cols} = {rows * cols} values, "
                       f"found {found}")
    return np.concatenate(chunks) if chunks else np.zeros(0)


def _refuse_big_endian(values: np.ndarray, name: str):
    """RigError if little-endian ``values`` look like big-endian float64."""
    def garbage(x):   # non-finite, or denormal (below the smallest normal float)
        tiny = (x != 0) & (np.abs(x) < np.finfo(float).tiny)
        return np.count_nonzero(~np.isfinite(x) | tiny)

    if values.size and garbage(values) and not garbage(values.byteswap()):
        raise RigError(f"{name}: binary values read as garbage (denormal or non-finite) "
                       "in little-endian order and as numbers in big-endian: libigl's "
                       "binary DMAT is little-endian; write the file again in that order "
                       "(kinlib.write_dmat) or as ASCII")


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
