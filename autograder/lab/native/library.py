"""Build ik_solve.c once with the system C compiler, cache it, load it with ctypes.

``load()`` returns the ``ctypes.PyDLL`` of ``ik_solve.c`` beside this file, or
None when it cannot be had (no compiler, a compile error, no shared
libraries); ``why_not()`` then says why. Nothing is downloaded. The build is
cached under ``$KINLIB_NATIVE_CACHE`` (else the user's cache folder) by the
SHA-256 of source, flags and compiler (``$CC`` or ``gcc``), written to a
temporary file and renamed. Flags keep every operation rounding as written
(``-O2``, ``-ffp-contract=off``, no ``-ffast-math``). ``KINLIB_NATIVE=0`` turns
it off. A PyDLL, so that Ctrl-C stops a long solve (``python_hooks()``).
Design notes: docs/internals.md, section autograder/lab/native/library.py.
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

SOURCE = Path(__file__).with_name("ik_solve.c")
FLAGS = ("-O3", "-std=c99", "-fPIC", "-shared", "-ffp-contract=off", "-fno-fast-math")

_loaded = {}        # "library": CDLL or None, "why": str


def cache_folder() -> Path:
    """Where built libraries are kept (see the module docstring)."""
    if os.environ.get("KINLIB_NATIVE_CACHE"):
        return Path(os.environ["KINLIB_NATIVE_CACHE"])
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "kinematics-workbook" / "native"


def compiler() -> str | None:
    """The C compiler's path ($CC or gcc), None if there is none."""
    return shutil.which(os.environ.get("CC", "gcc"))


def _build(cc: str) -> Path:
    version = subprocess.run([cc, "--version"], capture_output=True, text=True, check=True).stdout
    key = hashlib.sha256(SOURCE.read_bytes() + " ".join(FLAGS).encode() + version.encode()).hexdigest()
    target = cache_folder() / f"ik_solve-{key[:24]}.so"
    if target.is_file():
        return target
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(suffix=".so", dir=target.parent)
    os.close(handle)
    try:
        result = subprocess.run([cc, *FLAGS, "-o", temporary, str(SOURCE), "-lm"],
                                capture_output=True, text=True)
        if result.returncode != 0:
            raise RuntimeError(f"{cc} could not compile {SOURCE.name}:\n{result.stderr.strip()}")
        os.replace(temporary, target)
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)
    return target


class IKCall(ctypes.Structure):
    """ik_solve's arguments as one struct (ik_solve.c's IKCall): one pointer crosses per call."""
    _fields_ = [(name, kind) for kind, names in (
        (ctypes.c_int, "m"), (ctypes.c_void_p, "order parent rest length lower upper"), (ctypes.c_int, "k"),
        (ctypes.c_void_p, "effector targets"), (ctypes.c_int, "method iterations"),
        (ctypes.c_double, "tolerance converged enough"), (ctypes.c_int, "stall_window"),
        (ctypes.c_double, "stall_ratio"), (ctypes.c_int, "max_halvings starts"),
        (ctypes.c_void_p, "start_points z_out"), (ctypes.c_int, "capacity"),
        (ctypes.c_void_p, "energies seconds iterates info"), (ctypes.c_double, "time_limit"),
        (ctypes.c_void_p, "hooks")) for name in names.split()]


class PythonHooks(ctypes.Structure):
    """ik_solve.c's PythonHooks: the addresses of three functions of the running Python."""
    _fields_ = [("release_gil", ctypes.c_void_p), ("take_gil", ctypes.c_void_p),
                ("check_signals", ctypes.c_void_p)]


def python_hooks() -> PythonHooks:
    """PyEval_SaveThread, PyEval_RestoreThread and PyErr_CheckSignals of this interpreter."""
    return PythonHooks(*(ctypes.cast(getattr(ctypes.pythonapi, name), ctypes.c_void_p).value
                         for name in ("PyEval_SaveThread", "PyEval_RestoreThread", "PyErr_CheckSignals")))


def _declare(library):
    """ik_solve's signature (pointers are passed as addresses: numpy's ``array.ctypes.data``)."""
    pointer, c_int, c_double = ctypes.c_void_p, ctypes.c_int, ctypes.c_double
    library.ik_solve.restype = c_int
    library.ik_solve.argtypes = [
        c_int, pointer, pointer, pointer, pointer,        # m, order, parent, rest, length
        pointer, pointer, c_int, pointer, pointer,        # lower, upper, k, effector, targets
        c_int, c_int, c_double, c_double, c_double,       # method, iterations, tolerance, converged, enough
        c_int, c_double,                                  # stall_window, stall_ratio
        c_int, c_int, pointer, pointer, c_int,            # max_halvings, starts, start_points, z_out, capacity
        pointer, pointer, pointer, pointer,               # energies, seconds, iterates, info
        c_double, pointer]                                # time_limit, hooks
    library.ik_solve_call.restype = c_int
    library.ik_solve_call.argtypes = [ctypes.POINTER(IKCall)]
    library.ik_workspace_doubles.restype = ctypes.c_long
    library.ik_workspace_doubles.argtypes = [c_int, c_int]
    return library


def load():
    """The loaded library (ctypes.PyDLL), or None (``why_not()`` says why); built at most once per process."""
    if "library" not in _loaded:
        library, why = None, None
        if os.environ.get("KINLIB_NATIVE", "1") == "0":
            why = "turned off by KINLIB_NATIVE=0"
        elif compiler() is None:
            why = f"no C compiler ({os.environ.get('CC', 'gcc')}) on PATH"
        else:
            try:
                library = _declare(ctypes.PyDLL(str(_build(compiler()))))
            except (OSError, RuntimeError, subprocess.CalledProcessError) as error:
                why = str(error)
        _loaded.update(library=library, why=why)
    return _loaded["library"]


def why_not() -> str | None:
    """Why ``load()`` gave None (None when it gave the library)."""
    load()
    return _loaded["why"]


def forget():
    """Forget the loaded library (the next ``load()`` looks again; for tests)."""
    _loaded.clear()
