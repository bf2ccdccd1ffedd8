"""read_rig: load a rig in the course's JSON + mesh + DMAT format.

The JSON file (paths inside it are relative to the JSON file)::

    {"model":   {"file": "lamp.ply"},          # mesh: PLY (binary/ASCII), OBJ, OFF
     "weights": {"file": "lamp.dmat"},         # optional: (n, k) weights, DMAT
     "bones": [{"parent_id": -1, "weight_id": 0, "length": 0.5,
                "rest_T": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]],
                "xzx_min": [0,0,0], "xzx_max": [0,0,0],   # optional, degrees
                "xzx": [0,0,0],                           # optional, degrees
                "name": "elbow"}, ...],                   # optional: every bone or none
     "fk_animation": [{"bone_id": 2, "keys": [{"t": 0, "xzx": [0,0,0]}, ...]}],
     "ik_constraints": 4}                     # or a list [4, 8, ...]; optional

A bone's ``name`` (the project's rigs have them, data/generate_rigs.py; the
course's do not) is a label for menus: when one bone has it, every bone must,
each a different non-empty line of text (``read_bone_names``).

Missing limits are ``-inf`` / ``+inf``; ``±1e10`` (the course's "no limit") is read as is.
"""
from __future__ import annotations

import json
import re
import math
from pathlib import Path

import numpy as np

from .bone import Bone
from .dmat import read_dmat
from .mesh_io import read_mesh
from .rig import Rig
from .rig_error import RigError, file_label, read_regular_file
from .validate_skeleton import FILE_FIELD_NAMES, validate_skeleton

WEIGHT_MODES = ("required", "optional", "compute")
# Largest rig .json read_rig reads (the course's are < 20 KB; a 10,000-bone
# chain is 1.5 MB).
MAX_RIG_FILE_BYTES = 64 * 2**20
# JSON integers longer than this are read as ±inf (so a field that must be
# finite says so, naming itself); Python refuses int() of > 4300 digits.
MAX_INTEGER_DIGITS = 400
MAX_BONE_NAME_LENGTH = 80


def read_rig(path, weights: str = "required") -> Rig:
    """Read a rig file.

    Parameters
    ----------
    path : str or Path
        The rig's ``.json`` file.
    weights : {"required", "optional", "compute"}
        What to do when the JSON names no weights file or one that does not
        exist: ``"required"`` raises RigError (if it names one), ``"optional"``
        returns ``W=None``, ``"compute"`` computes smooth weights from the mesh
        and skeleton (``kinlib.automatic_weights``, needs scipy).

    Returns
    -------
    Rig

    Raises
    ------
    RigError
        For any malformed or missing input; the message names the file and
        the field.
    """
    if weights not in WEIGHT_MODES:
        raise ValueError(f"read_rig: weights must be one of {WEIGHT_MODES}, got {weights!r}")
    path = Path(path)
    name = file_label(path)
    doc = _read_document(path, name)
    skeleton = [_bone(b, f"{name}: bones[{i}]")
                for i, b in enumerate(_list(_key(doc, "bones", name), f"{name}: bones"))]
    _bone_names(doc["bones"], name)   # checked here, read by read_bone_names
    mesh_file = path.parent / _file_entry(_key(doc, "model", name), f"{name}: model")
    V, F = _read_part(read_mesh, mesh_file, f"{name}: model.file")
    W = _read_weights(doc, path, name, mesh_file, len(V), weights)
    validate_skeleton(skeleton, None if W is None else W.shape[1],
                      where=f"{name}: bones", field_names=FILE_FIELD_NAMES,
                      angles_within_limits=True)
    if W is None and weights == "compute":
        from .automatic_weights import automatic_weights
        W = automatic_weights(V, F, skeleton)
    return Rig(V=V, F=F, skeleton=skeleton, W=W,
               fk_anim=_read_fk_animation(doc, name, len(skeleton)),
               ik_constraints=_read_ik_constraints(doc, name, len(skeleton)),
               name=path.stem, path=path)


def read_bone_names(path) -> tuple[str, ...] | None:
    """The bones' names in a rig file (``bones[i].name``), or None where it has none.

    Parameters
    ----------
    path : str or Path
        The rig's ``.json`` file.

    Raises
    ------
    RigError
        If the file is not a rig's JSON object with a list ``bones``, or only
        some bones have a name, or a name is not a non-empty line of text of
        at most ``MAX_BONE_NAME_LENGTH`` characters, or two bones have the
        same name.
    """
    path = Path(path)
    name = file_label(path)
    doc = _read_document(path, name)
    return _bone_names(_list(_key(doc, "bones", name), f"{name}: bones"), name)


# ---- the parts of a rig file, in the order read_rig reads them ---------------

def _read_document(path: Path, name: str) -> dict:
    """The rig file's JSON object; RigError if it is not a readable JSON object."""
    data = read_regular_file(path, MAX_RIG_FILE_BYTES, "rig file")
    try:
        text = data.decode("utf-8-sig")  # -sig: accept a leading BOM
    except UnicodeDecodeError:  # e.g. the .ply was passed instead of the .json
        raise RigError(f"{name}: not a JSON text file (is it the mesh or the "
                       "weights instead of the rig's .json?)") from None
    doc = _parse_json(text, name)
    if not isinstance(doc, dict):
        raise RigError(f"{name}: expected a JSON object at the top level")
    return doc


def _bone_names(bones: list, name: str) -> tuple[str, ...] | None:
    """Every bone's ``name``, or None where no bone has one (the rule: read_bone_names)."""
    named = [i for i, bone in enumerate(bones) if isinstance(bone, dict) and "name" in bone]
    if not named:
        return None
    if len(named) != len(bones):
        missing = next(i for i in range(len(bones)) if i not in set(named))
        raise RigError(f"{name}: bones[{missing}].name: missing, but bones[{named[0]}] has one "
                       "(names are given for every bone or for none)")
    names = []
    for i, bone in enumerate(bones):
        label = bone["name"]
        where = f"{name}: bones[{i}].name"
        if not isinstance(label, str) or not label.strip():
            raise RigError(f"{where}: expected a non-empty text, got {_describe(label)}")
        if len(label) > MAX_BONE_NAME_LENGTH or not label.isprintable():
            raise RigError(f"{where}: expected one line of at most {MAX_BONE_NAME_LENGTH} printable "
                           f"characters, got {_describe(label)}")
        if label in names:
            raise RigError(f"{where}: {label!r} is already the name of bones[{names.index(label)}]")
        names.append(label)
    return tuple(names)


def _read_weights(doc: dict, path: Path, name: str, mesh_file: Path, vertices: int,
                  weights: str):
    """The (vertices, k) weights the rig file names, or None (none named, or missing
    and ``weights`` is not ``"required"``); RigError if they are unusable."""
    if "weights" not in doc:
        return None
    weights_file = path.parent / _file_entry(doc["weights"], f"{name}: weights")
    where = f"{name}: weights.file: {file_label(weights_file)}"
    try:
        W = _read_part(read_dmat, weights_file, f"{name}: weights.file")
    except RigError as error:
        if not error.missing:   # a directory, a FIFO, /dev/zero: an error in every mode
            raise
        if weights == "required":
            raise RigError(f"{where} not found at {weights_file} (read_rig(..., "
                           "weights='optional') loads the rig without weights, "
                           "weights='compute' computes them)") from None
        return None
    if W.shape[0] != vertices:
        raise RigError(f"{where}: has {W.shape[0]} rows but "
                       f"{file_label(mesh_file)} has {vertices} vertices")
    if not np.all(np.isfinite(W)):
        raise RigError(f"{where}: contains NaN or infinity")
    if np.any(W < 0):
        row, column = np.argwhere(W < 0)[0]
        raise RigError(f"{where}: weights must be >= 0, got W[{row}, {column}] "
                       f"= {W[row, column]:g} (linear blend skinning would "
                       "pull the vertex away from the bone)")
    return W


def _read_fk_animation(doc: dict, name: str, m: int) -> list:
    """``fk_animation`` as keys per bone (``Rig.fk_anim``): m lists of (t, (3,) xzx), sorted by t."""
    fk_anim = [[] for _ in range(m)]
    animated = set()  # not `if fk_anim[bone_id]`: an entry may have no keys
    for i, entry in enumerate(_list(doc.get("fk_animation", []), f"{name}: fk_animation")):
        where = f"{name}: fk_animation[{i}]"
        bone_id = _index(_key(entry, "bone_id", where), f"{where}.bone_id", 0, m)
        if bone_id in animated:
            raise RigError(f"{where}.bone_id: bone {bone_id} is animated twice")
        animated.add(bone_id)
        keys = [(_number(_key(k, "t", f"{where}.keys[{j}]"), f"{where}.keys[{j}].t"),
                 _vector(_key(k, "xzx", f"{where}.keys[{j}]"), 3, f"{where}.keys[{j}].xzx"))
                for j, k in enumerate(_list(_key(entry, "keys", where), f"{where}.keys"))]
        keys.sort(key=lambda key: key[0])
        for (t, _), (t_next, _) in zip(keys, keys[1:]):
            if t == t_next:
                raise RigError(f"{where}.keys: two keys at the same time t = {t:g}")
        fk_anim[bone_id] = keys
    return fk_anim


def _read_ik_constraints(doc: dict, name: str, m: int) -> np.ndarray:
    """``ik_constraints`` (one bone index or a list of them; none if absent) as an int64 array."""
    raw = doc.get("ik_constraints", [])
    if isinstance(raw, list):
        ik = [_index(b, f"{name}: ik_constraints[{i}]", 0, m) for i, b in enumerate(raw)]
    else:  # a single bone index
        ik = [_index(raw, f"{name}: ik_constraints", 0, m)]
    return np.array(ik, dtype=np.int64)


# ---- small checked readers; each names the field it reads -------------------

MAX_JSON_DEPTH = 990
"""Deepest nesting of lists and objects read_rig parses. A rig needs a handful of
levels; Python's parser stops near its recursion limit (about 1000 on 3.11) or far
deeper (3.12 and newer), so the limit is ours, the same on every Python."""
_JSON_STRING_OR_BRACKET = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}]')


def _json_depth(text: str) -> int:
    """How deep lists and objects nest in ``text`` (brackets inside strings do not count)."""
    depth = deepest = 0
    for match in _JSON_STRING_OR_BRACKET.finditer(text):
        bracket = match.group()
        if bracket in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif bracket in "]}":
            depth -= 1
    return deepest


class _DuplicateKeys(dict):
    """A JSON object that has a key twice (``duplicate``: the first such key).

    The parser builds objects inside out and does not say where they are, so
    ``_parse_json`` marks them and then looks for the first one, to name where
    it is (``bones[3]``) in its error."""
    duplicate = None


def _first_duplicate(doc) -> tuple[str, str]:
    """(where, key) of the first ``_DuplicateKeys`` in ``doc`` (in file order), e.g. ("bones[3]", "length");
    where is "" at the top level. Walks with a stack, not recursion (documents nest up to 990 deep)."""
    stack = [(doc, "")]
    while stack:
        value, where = stack.pop()
        if isinstance(value, _DuplicateKeys):
            return where, value.duplicate
        if isinstance(value, dict):
            items = [(item, f"{where}.{key}" if where else key) if key.isidentifier()
                     else (item, f"{where}[{_describe(key)}]") for key, item in value.items()]
        elif isinstance(value, list):
            items = [(item, f"{where}[{i}]") for i, item in enumerate(value)]
        else:
            continue
        stack.extend(reversed(items))
    raise AssertionError("_first_duplicate: no object with a duplicate key")  # pragma: no cover


def _parse_json(text: str, name: str):
    """The JSON document in ``text``; RigError for bad JSON, duplicate keys (naming
    where, e.g. ``bones[3]``), nesting deeper than MAX_JSON_DEPTH."""
    duplicates = []

    def pairs(items):
        obj = dict(items)
        if len(obj) < len(items):
            keys = set()
            for key, _ in items:
                if key in keys:
                    break
                keys.add(key)
            obj = _DuplicateKeys(items)
            obj.duplicate = key
            duplicates.append(obj)
        return obj

    def integer(literal):
        return int(literal) if len(literal) <= MAX_INTEGER_DIGITS else float(literal)

    too_deep = RigError(f"{name}: JSON nested too deep (lists or objects inside each other "
                        f"more than {MAX_JSON_DEPTH} levels deep)")
    if _json_depth(text) > MAX_JSON_DEPTH:
        raise too_deep
    try:
        doc = json.loads(text, object_pairs_hook=pairs, parse_int=integer)
    except json.JSONDecodeError as error:
        raise RigError(f"{name}: invalid JSON at line {error.lineno} column "
                       f"{error.colno}: {error.msg}") from None
    except RecursionError:   # a Python whose parser stops sooner than MAX_JSON_DEPTH
        raise too_deep from None
    if duplicates:
        where, key = _first_duplicate(doc)
        raise RigError(f"{name}: {where + ': ' if where else ''}duplicate key {_describe(key)} in one "
                       "JSON object (JSON readers differ in which one they keep)")
    return doc


def _describe(value, limit: int = 60) -> str:
    """A short text for a JSON value in a message: containers by their type and
    size (json.dumps of a value nested 900 deep can hit the recursion limit)."""
    if isinstance(value, (list, dict)):
        return f"a {'list' if isinstance(value, list) else 'JSON object'} of {len(value)} items"
    text = json.dumps(value)
    return text if len(text) <= limit else text[:limit] + "..."


def _read_part(reader, file, where):
    """``reader(file)``, with ``where`` (e.g. ``"lamp.json: model.file"``)
    put in front of the message of any RigError."""
    try:
        return reader(file)
    except RigError as error:
        raise RigError(f"{where}: {error}", missing=error.missing) from None


def _key(obj, key, where):
    if not isinstance(obj, dict):
        raise RigError(f"{where}: expected a JSON object, got {type(obj).__name__}")
    if key not in obj:
        raise RigError(f"{where}: missing key {key!r}")
    return obj[key]


def _list(value, where):
    if not isinstance(value, list):
        raise RigError(f"{where}: expected a list, got {type(value).__name__}")
    return value


def _file_entry(value, where):
    file = _key(value, "file", where)
    if not isinstance(file, str) or not file:
        raise RigError(f"{where}.file: expected a file name, got {_describe(file)}")
    if "\0" in file:   # the OS cannot open it (Python's open raises a ValueError naming nothing)
        raise RigError(f"{where}.file: a file name cannot hold a NUL byte, got {_describe(file)}")
    return file


def _number(value, where, finite=True):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise RigError(f"{where}: expected a number, got {_describe(value)}")
    try:
        number = float(value)  # JSON integers have no size limit
    except OverflowError:
        number = math.inf if value > 0 else -math.inf
    if math.isnan(number):
        raise RigError(f"{where}: expected a number, got NaN")
    if finite and math.isinf(number):
        raise RigError(f"{where}: expected a finite number, got {number}")
    return number


def _index(value, where, low, high):
    number = _number(value, where)
    if number != int(number) or not low <= number < high:
        raise RigError(f"{where}: expected an integer in {low}..{high - 1}, got {value}")
    return int(number)


def _vector(value, n, where, finite=True):
    if not isinstance(value, list) or len(value) != n:
        got = len(value) if isinstance(value, list) else type(value).__name__
        raise RigError(f"{where}: expected {n} numbers, got {got}")
    return np.array([_number(v, f"{where}[{k}]", finite) for k, v in enumerate(value)])


def _bone(obj, where) -> Bone:
    parent = _number(_key(obj, "parent_id", where), f"{where}.parent_id")
    weight = _number(_key(obj, "weight_id", where), f"{where}.weight_id")
    for field, value in (("parent_id", parent), ("weight_id", weight)):
        if value != int(value):
            raise RigError(f"{where}.{field}: expected an integer, got {value}")
    rest = _key(obj, "rest_T", where)
    if not isinstance(rest, list) or len(rest) != 4:
        got = len(rest) if isinstance(rest, list) else type(rest).__name__
        raise RigError(f"{where}.rest_T: expected 4 rows of 4 numbers, got {got}")
    rest_T = np.array([_vector(row, 4, f"{where}.rest_T[{r}]") for r, row in enumerate(rest)])
    optional = {k: _vector(obj[k], 3, f"{where}.{k}", finite=(k == "xzx"))
                for k in ("xzx", "xzx_min", "xzx_max") if k in obj}
    return Bone(parent_index=int(parent), weight_index=int(weight), rest_T=rest_T,
                length=_number(_key(obj, "length", where), f"{where}.length"), **optional)
