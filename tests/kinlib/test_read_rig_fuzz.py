"""A seeded fuzz test of read_rig: no file may crash it, hang it or make it eat memory.

Variants of the bundled rigs in data/ (and of the course rigs, when
../shared/course-data is there): JSON mutations (values swapped for hostile
ones, keys dropped or doubled, text cut, garbled or nested deep), truncated
and garbled PLY meshes and DMAT weights (ASCII and binary, big-endian), and
special files in place of any of the three (/dev/zero, /dev/urandom, a
FIFO, a directory, ``/``). Every variant must give either a Rig or a
RigError whose message starts with the rig file's name; anything else (an
other exception, SystemExit, a hang, a MemoryError) fails the test.

The variants run in a child process (``python tests/kinlib/test_read_rig_fuzz.py
SEED COUNT FOLDER``) with a bound on its address space, so that a reader
that tries to load GBs fails with MemoryError instead of slowing the
machine, and an alarm per variant, so that a hang is reported as one.
Run by hand with a seed and count to look for more: the child prints one
line per bad variant and a summary as JSON.
"""
from __future__ import annotations

import json
import os
import random
import resource
import shutil
import signal
import subprocess
import sys
import traceback
from pathlib import Path

TESTS = Path(__file__).resolve().parents[1]
REPO = TESTS.parent
ADDRESS_SPACE = 3 * 2**30       # of the fuzzing child: numpy + meshio need ~1 GB
VARIANT_SECONDS = 30            # a variant still reading after this is a hang
SEED = 15
VARIANTS = 2000


# ---- the child: make variants and read them ------------------------------------

def sources() -> list[Path]:
    """The rig .json files to mutate: data/ and, when present, the course's."""
    found = [REPO / "data" / f"{name}.json" for name in ("robot-arm", "desk-lamp", "hand", "tentacle")]
    from autograder.course_rigs import course_data_path

    course = course_data_path()
    found += sorted(course.glob("*.json")) if course.is_dir() else []
    return found


def _paths(value, prefix=()):
    """Every path (tuple of keys/indices) into a JSON value."""
    yield prefix
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _paths(item, prefix + (key,))
    elif isinstance(value, list):
        for index, item in enumerate(value):
            yield from _paths(item, prefix + (index,))


def _hostile_value(rng: random.Random):
    return rng.choice([
        None, True, False, 0, -1, 1, 2, 3, 7, 10**6, -10**6, 0.5, -0.0, 1e308, -1e308, 1e-320,
        float("nan"), float("inf"), float("-inf"), "", "x", "/", "/dev/zero", "..", "nowhere.ply",
        "robot-arm.json", [], {}, [0], [0, 0], [0, 0, 0], [0, 0, 0, 0], [[0] * 4] * 4,
        [float("inf")] * 3, [float("-inf")] * 3, [1e10] * 3, [-1e10] * 3, [[1, 0, 0, 0]] * 3,
        {"file": "/dev/zero"}, {"file": ""}, {"file": 5}, [[[[]]]], "é" * 50,
        [200, 200, 200], [-200, -200, -200],
    ])


def _set(doc, path, value):
    target = doc
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value


def _delete(doc, path):
    target = doc
    for key in path[:-1]:
        target = target[key]
    del target[path[-1]]


def mutate_json(text: str, rng: random.Random) -> str:
    """One to three mutations of a rig's JSON text (some leave it valid)."""
    doc = json.loads(text)
    for _ in range(rng.randint(1, 3)):
        kind = rng.random()
        paths = [p for p in _paths(doc) if p]
        if kind < 0.45 and paths:
            _set(doc, rng.choice(paths), _hostile_value(rng))
        elif kind < 0.6 and paths:
            path = rng.choice(paths)
            try:
                _delete(doc, path)
            except (KeyError, IndexError, TypeError):
                pass
        elif kind < 0.7 and paths:   # a number nudged: small changes that may still load
            numbers = [p for p in paths if isinstance(_get(doc, p), (int, float))
                       and not isinstance(_get(doc, p), bool)]
            if numbers:
                path = rng.choice(numbers)
                _set(doc, path, _get(doc, path) + rng.choice([1, -1, 0.5, 1e-9, 360, -360]))
        elif kind < 0.8 and isinstance(doc.get("bones"), list) and doc["bones"]:
            bones = doc["bones"]   # a bone doubled or dropped: parents and weights shift
            i = rng.randrange(len(bones))
            if rng.random() < 0.5:
                bones.insert(i, json.loads(json.dumps(bones[i])))
            else:
                del bones[i]
        else:
            break
    text = json.dumps(doc)
    kind = rng.random()
    if kind < 0.15:      # text cut short
        text = text[:rng.randrange(len(text) + 1)]
    elif kind < 0.25:    # a few characters garbled
        chars = list(text)
        for _ in range(rng.randint(1, 5)):
            chars[rng.randrange(len(chars))] = rng.choice('[]{}",:0-eE.x\\\x00')
        text = "".join(chars)
    elif kind < 0.32:    # nested deep, in the value of a field or at the top
        depth = rng.choice([50, 999, 1000, 5000, 100_000])
        nested = "[" * depth + "]" * depth
        text = text.replace('"length": ', '"length": ' + nested + ', "x": ', 1) \
            if rng.random() < 0.5 else nested
    elif kind < 0.38:    # a huge integer literal
        digits = "9" * rng.choice([400, 4301, 20_000])
        text = text.replace('"parent_id": -1', '"parent_id": ' + digits, 1) \
            if rng.random() < 0.5 else text.replace('"length": ', '"length": -' + digits + ', "y": ', 1)
    elif kind < 0.44:    # a key twice
        text = text.replace('"bones": ', '"bones": [], "bones": ', 1)
    return text


def _get(doc, path):
    for key in path:
        doc = doc[key]
    return doc


def mutate_bytes(data: bytes, rng: random.Random, header_words: list[bytes]) -> bytes:
    """A mesh or DMAT file cut, garbled, emptied, or with its header edited."""
    kind = rng.random()
    if kind < 0.15:
        return data[:rng.randrange(len(data) + 1)]
    if kind < 0.3:   # cut in the header, or just after it
        return data[:rng.randrange(min(len(data), 500) + 1)]
    if kind < 0.4:
        return b""
    if kind < 0.6:
        out = bytearray(data)
        for _ in range(rng.randint(1, 8)):
            position = rng.randrange(min(len(out), 400)) if rng.random() < 0.7 else rng.randrange(len(out))
            out[position] = rng.randrange(256)
        return bytes(out)
    if kind < 0.8:   # a count or keyword in the header replaced
        head, body = data[:400], data[400:]
        words = head.split(b" ")
        i = rng.randrange(len(words))
        words[i] = rng.choice(header_words)
        return b" ".join(words) + body
    return data + bytes(rng.randrange(256) for _ in range(rng.randint(1, 64)))


PLY_WORDS = [b"0", b"-1", b"999999999999", b"18446744073709551617", b"binary_big_endian",
             b"ascii", b"double", b"uchar", b"list", b"face", b"vertex", b"end_header", b"x", b""]
DMAT_WORDS = [b"0", b"1", b"-1", b"999999999999", b"9" * 5000, b"\xb2", b"x", b"", b"0\n0"]


def big_endian_dmat(W) -> bytes:
    import numpy as np

    cols_rows = f"0 0\n{W.shape[1]} {W.shape[0]}\n".encode()
    return cols_rows + np.asarray(W, dtype=float).T.astype(">f8").tobytes()


SPECIAL = ("/dev/zero", "/dev/urandom", "fifo", "directory", "/", "missing")


def place_special(path: Path, kind: str):
    """Replace ``path`` by a special file (a symlink to a device or ``/``, a FIFO, a
    directory) or, for ``"missing"``, by nothing (also used by test_read_rig_hostile)."""
    if path.is_symlink() or path.is_file():
        path.unlink()
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "directory":
        path.mkdir()
    elif kind != "missing":
        path.symlink_to(kind)


def variant(source: Path, folder: Path, rng: random.Random) -> tuple[Path, str]:
    """Write one variant of ``source`` into the empty ``folder``; return its
    .json and a short description. Unchanged files are symlinks to the originals."""
    doc = json.loads(source.read_text())
    parts = {"json": source}
    for key in ("model", "weights"):
        entry = doc.get(key)
        if isinstance(entry, dict) and (source.parent / entry.get("file", "")).is_file():
            parts[key] = source.parent / entry["file"]
    for key, original in parts.items():
        (folder / original.name).symlink_to(original)
    rig = folder / source.name
    kind = rng.choice(["json"] * 5 + ["model"] * 2 + ["weights"] * 2 + ["special"])
    if kind == "json":
        rig.unlink()
        rig.write_text(mutate_json(source.read_text(), rng))
        return rig, "json"
    if kind in parts and kind != "json":
        target = folder / parts[kind].name
        data = parts[kind].read_bytes()
        target.unlink()
        if kind == "weights" and rng.random() < 0.15:
            from kinlib import read_dmat
            target.write_bytes(big_endian_dmat(read_dmat(parts[kind])))
            return rig, "weights big-endian"
        if kind == "model" and rng.random() < 0.15:   # the ASCII variant of the mesh
            from kinlib import read_mesh, write_mesh
            write_mesh(target, *read_mesh(parts[kind]), binary=False)
            data = target.read_bytes()
            kind = "model ascii"
        words = PLY_WORDS if kind.startswith("model") else DMAT_WORDS
        target.write_bytes(mutate_bytes(data, rng, words))
        return rig, kind
    which = rng.choice([k for k in parts])
    special = rng.choice(SPECIAL)
    place_special(folder / parts[which].name, special)
    return rig, f"special {which} -> {special}"


def fuzz(seed: int, count: int, work: Path) -> dict:
    """Read ``count`` variants; the summary counts loads, RigErrors and failures."""
    from kinlib import RigError, read_rig

    rng = random.Random(seed)
    rigs = sources()
    summary = {"loaded": 0, "rig_error": 0, "bad": []}

    def alarm(signum, frame):
        raise TimeoutError(f"still reading after {VARIANT_SECONDS} s")

    signal.signal(signal.SIGALRM, alarm)
    for number in range(count):
        folder = work / f"v{number}"
        folder.mkdir()
        source = rigs[number % len(rigs)]
        rig, description = variant(source, folder, rng)
        mode = rng.choice(["required", "optional"])
        signal.alarm(VARIANT_SECONDS)
        try:
            read_rig(rig, weights=mode)
            summary["loaded"] += 1
        except RigError as error:
            if not str(error).startswith(f"{rig.name}: "):
                summary["bad"].append(f"{number} {source.name} {description}: message names "
                                      f"no file: {str(error)[:200]}")
            summary["rig_error"] += 1
        except BaseException as error:  # noqa: BLE001 - exactly what the test looks for
            last = traceback.extract_tb(error.__traceback__)[-1]
            summary["bad"].append(f"{number} {source.name} {description} ({mode}): "
                                  f"{type(error).__name__}: {str(error)[:200]} "
                                  f"at {Path(last.filename).name}:{last.lineno}")
        finally:
            signal.alarm(0)
        shutil.rmtree(folder)
    summary["max_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return summary


def main(argv):
    seed, count, work = int(argv[0]), int(argv[1]), Path(argv[2])
    resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE, ADDRESS_SPACE))
    sys.path.insert(0, str(REPO))
    summary = fuzz(seed, count, work)
    for line in summary["bad"]:
        print(line, file=sys.stderr)
    print(json.dumps(summary))


# ---- the test ----------------------------------------------------------------------

def test_no_variant_of_a_rig_gets_past_read_rig_with_anything_but_a_rig_or_a_rig_error(tmp_path):
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    run = subprocess.run([sys.executable, __file__, str(SEED), str(VARIANTS), str(tmp_path)],
                         capture_output=True, text=True, env=env, cwd=REPO)
    assert run.returncode == 0, run.stderr[-3000:]
    summary = json.loads(run.stdout.strip().splitlines()[-1])
    assert summary["bad"] == [], "\n".join(summary["bad"][:30])
    assert summary["loaded"] + summary["rig_error"] == VARIANTS
    # The variants reach both outcomes: some still load, most are refused.
    assert summary["loaded"] >= VARIANTS // 50 and summary["rig_error"] >= VARIANTS // 2, summary
    assert summary["max_rss_mb"] < 1500, summary   # no variant made the reader load GBs


if __name__ == "__main__":
    main(sys.argv[1:])
