"""Check the submissions corpus against the reference solution.

Run from the repository root, either way::

    .venv/bin/python -m tests.submissions.check_corpus
    .venv/bin/python tests/submissions/check_corpus.py [--scale N] [-v] [NAME ...]

Every file of the corpus (``mutants/*.py``, ``alternatives/*.py``; see build.py)
becomes a full submission (``build.submission_text``), its target's
dependencies swapped for the reference's (``autograder.reference.BUILDS_ON``),
and its target is compared with the reference on a fixed battery of inputs:
return values, exceptions, side effects and time. The base solution is
checked too, isolated and "chained". Tolerances: 1e-10, except 1e-6 for the
kinematic Jacobian (1e-5 for the chained IK gradient); line-search steps
exactly. Prints one line per snippet, "agrees (max diff ...)" or "differs
(how)"; exits 1 if a mutant agrees or an alternative (or the base) differs.
Design notes (why these tolerances): docs/internals.md, section tests/submissions/check_corpus.py.
"""
from __future__ import annotations

import argparse
import importlib.util
import math
import signal
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

import kinlib  # noqa: E402
from kinlib.random_skeleton import permute_bones, random_pose, random_skeleton  # noqa: E402
from autograder import reference  # noqa: E402


def _load_build():
    spec = importlib.util.spec_from_file_location("_submissions_build", HERE / "build.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


build = _load_build()
NAMES = build.FUNCTION_NAMES

TOL = 1e-10
TOLERANCES = {"kinematics_jacobian": 1e-6}                 # whole target
KEY_TOLERANCES = {"chained": {"grad": 1e-5, "J": 1e-6}}    # entries of a case, by mode
CASE_SECONDS = 5.0                       # time allowed per case, except:
CASE_SECONDS_BY_TARGET = {"line_search": 1.0}  # the reference needs < 10 ms per case
LS_MIN_HALVINGS, LS_MAX_HALVINGS = 30, 100


# ---------------------------------------------------------------------------
# Running a case: timer, exceptions
# ---------------------------------------------------------------------------

class Outcome:
    """A call that did not return: it raised, or it ran out of time."""

    def __init__(self, kind: str, detail: str = ""):
        self.kind, self.detail = kind, detail

    def __eq__(self, other):
        return isinstance(other, Outcome) and self.kind == other.kind

    def __repr__(self):
        return self.kind + (f" ({self.detail})" if self.detail else "")


class _Timeout(BaseException):  # BaseException: a submission's `except Exception` can't eat it
    pass


def _on_alarm(signum, frame):
    raise _Timeout()


def run_case(case, fn, seconds=CASE_SECONDS):
    old = signal.signal(signal.SIGALRM, _on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        with np.errstate(all="ignore"):
            return case(fn)
    except _Timeout:
        return Outcome("timed out", f"> {seconds:g} s")
    except Exception as error:  # noqa: BLE001 - a submission may raise anything
        return Outcome(f"raises {type(error).__name__}", str(error)[:80])
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


# ---------------------------------------------------------------------------
# Comparing what a case recorded
# ---------------------------------------------------------------------------

class Step:
    """A line-search result with what is needed to judge it against the spec."""

    def __init__(self, sigma, max_step, descends):
        self.sigma, self.max_step, self.descends = sigma, float(max_step), bool(descends)

    def __repr__(self):
        return f"sigma={self.sigma!r}"


def _halvings(sigma, max_step):
    k = math.log2(max_step / sigma)
    return int(round(k)) if abs(k - round(k)) < 1e-9 else None


def compare_step(ref: Step, sub: Step):
    """None if ``sub`` is a step the spec allows where the reference gives ``ref``."""
    try:
        s = float(sub.sigma)
    except (TypeError, ValueError):
        return f"returned {sub.sigma!r}, not a float"
    r = ref.sigma
    if s == r:
        return None
    # Another cap from 30 to 100 halvings: below max_step/2^30 either may give up ...
    if s == 0.0 and r > 0 and _halvings(r, ref.max_step) > LS_MIN_HALVINGS:
        return None
    # ... or a larger cap may still find a strictly lower step the reference did not try.
    if r == 0.0 and s > 0 and sub.descends:
        k = _halvings(s, ref.max_step)
        if k is not None and 64 < k <= LS_MAX_HALVINGS:
            return None
    return f"sigma {s!r} instead of {r!r}"


def compare(ref, sub, tol, key_tol, path="value"):
    """Return (difference or None, max numeric difference)."""
    if isinstance(ref, Outcome) or isinstance(sub, Outcome):
        if isinstance(ref, Outcome) and isinstance(sub, Outcome) and ref == sub:
            return None, 0.0
        return f"{path}: {_short(sub)} where the reference gives {_short(ref)}", math.inf
    if isinstance(ref, Step):
        if not isinstance(sub, Step):
            return f"{path}: {sub!r} instead of a step", math.inf
        return compare_step(ref, sub), 0.0
    if isinstance(ref, dict):
        worst = 0.0
        for key in ref:
            if key not in sub:
                return f"{path}: {key} missing", math.inf
            problem, diff = compare(ref[key], sub[key], key_tol.get(key, tol), key_tol, key)
            if problem:
                return problem, diff
            worst = max(worst, diff)
        return None, worst
    if isinstance(ref, (bool, str)):
        if ref != sub:
            return f"{path}: {sub!r} instead of {ref!r}", math.inf
        return None, 0.0
    # numbers and arrays
    try:
        a = np.asarray(ref, dtype=float)
        b = np.asarray(sub, dtype=float)
    except (TypeError, ValueError):
        return f"{path}: {type(sub).__name__} is not numeric", math.inf
    if a.shape != b.shape:
        return f"{path}: shape {b.shape} instead of {a.shape}", math.inf
    finite = np.isfinite(a)
    if not np.array_equal(np.isfinite(b), finite) or not np.array_equal(a[~finite], b[~finite]):
        return f"{path}: non-finite entries (nan/inf) differ", math.inf
    diff = float(np.max(np.abs(a[finite] - b[finite]), initial=0.0))
    if diff > tol:
        return f"{path}: max |diff| {diff:.3g} > {tol:g}", diff
    return None, diff


def _short(value):
    text = repr(value)
    return text if len(text) < 60 else text[:57] + "..."


# ---------------------------------------------------------------------------
# Inputs
# ---------------------------------------------------------------------------

_RIGS = {}


def rig(name):
    """A fresh copy of a bundled rig's skeleton, V and W (read once)."""
    if name not in _RIGS:
        _RIGS[name] = kinlib.bundled_rig(name)
    r = _RIGS[name]
    return ([bone.copy() for bone in r.skeleton], r.V.copy(),
            None if r.W is None else r.W.copy(), r)


def skeleton_of(seed, m, **options):
    return random_skeleton(np.random.default_rng(seed), m, **options)


def posed(seed, m, within_limits=False, **options):
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng, m, **options)
    return reference.copy_skeleton_at(skeleton, random_pose(rng, skeleton, within_limits)), rng


def snapshot(skeleton):
    return [(b.parent_index, b.weight_index, b.length, b.rest_T.copy(), b.xzx.copy(),
             b.xzx_min.copy(), b.xzx_max.copy()) for b in skeleton]


def unchanged(skeleton, snap):
    if len(skeleton) != len(snap):
        return False
    for bone, (p, w, length, *arrays) in zip(skeleton, snap):
        if (bone.parent_index, bone.weight_index, bone.length) != (p, w, length):
            return False
        now = (bone.rest_T, bone.xzx, bone.xzx_min, bone.xzx_max)
        if not all(np.array_equal(x, y) for x, y in zip(now, arrays)):
            return False
    return True


def bone_arrays(skeleton):
    return [a for b in skeleton for a in (b.rest_T, b.xzx, b.xzx_min, b.xzx_max)]


def shares(x, arrays):
    return any(isinstance(x, np.ndarray) and np.shares_memory(x, a) for a in arrays)


# ---------------------------------------------------------------------------
# Batteries: label -> case(fn) -> recorded value, one battery per function
# ---------------------------------------------------------------------------

def battery_euler(scale):
    golden = np.array([[0, 0, 0], [90, 0, 0], [0, 90, 0], [0, 0, 90], [-90, 45, 30],
                       [180, -180, 180], [360, 720, -360], [1e-7, -1e-7, 1e-7],
                       [12.5, -73.25, 200.0], [-1e4, 3e3, 0.1]], dtype=float)

    def many(angles):
        def case(fn):
            inputs = [a.copy() for a in angles]
            out = np.array([fn(a) for a in inputs])
            return {"E": out, "input unchanged": all(np.array_equal(a, b)
                                                     for a, b in zip(inputs, angles))}
        return case

    cases = {"golden angles": many(list(golden))}
    for seed in range(2 * scale):
        cases[f"20 random angles in [-720, 720], seed {seed}"] = many(
            list(np.random.default_rng(seed).uniform(-720, 720, size=(20, 3))))
    cases["list [30, -45, 60]"] = lambda fn: fn([30.0, -45.0, 60.0])
    cases["int tuple (90, 45, -30)"] = lambda fn: fn((90, 45, -30))
    return cases


def battery_forward_kinematics(scale):
    def random_case(seed, m, within_limits=False, zero=False, **options):
        def case(fn):
            skeleton, _ = posed(seed, m, within_limits, **options)
            if zero:
                skeleton = reference.copy_skeleton_at(skeleton, np.zeros(3 * m))
            snap = snapshot(skeleton)
            return {"T": fn(skeleton), "skeleton unchanged": unchanged(skeleton, snap)}
        return case

    def rig_case(name, seed):
        def case(fn):
            skeleton, *_ = rig(name)
            A = random_pose(np.random.default_rng(seed), skeleton)
            skeleton = reference.copy_skeleton_at(skeleton, A)
            return {"T": fn(skeleton)}
        return case

    def single_bent_bone(fn):
        rest = np.eye(4)
        rest[:3, 3] = [1, 2, 3]
        return fn([kinlib.Bone(-1, 0, rest, 2.0, [0, 90, 0])])

    def chain_tip_first(fn):
        skeleton, *_ = rig("tentacle")
        skeleton = reference.copy_skeleton_at(skeleton, random_pose(np.random.default_rng(3), skeleton))
        return {"T": fn(permute_bones(skeleton, np.arange(len(skeleton))[::-1]))}

    cases = {}
    for seed in range(6 * scale):
        m = 1 + seed % 10
        cases[f"random_skeleton(seed={seed}, m={m}, shuffled), random pose"] = random_case(seed, m)
    cases["rig tentacle (a chain of all its bones) listed tip first"] = chain_tip_first
    cases["random_skeleton(seed=100, m=9, root_probability=0.5), random pose"] = random_case(
        100, 9, root_probability=0.5)
    cases["random_skeleton(seed=101, m=7), rest pose"] = random_case(101, 7, zero=True)
    cases["one root bone, rest_T translated by (1,2,3), xzx (0,90,0)"] = single_bent_bone
    for name in kinlib.BUNDLED_RIGS:
        cases[f"rig {name}, random pose within limits"] = rig_case(name, 7)
    return cases


def battery_transformed_tips(scale):
    def random_case(seed, m, k=None, as_list=False):
        def case(fn):
            skeleton, rng = posed(seed, m, False)
            b = np.arange(m) if k is None else rng.integers(0, m, size=k)
            if as_list:
                b = [int(i) for i in b]
            snap = snapshot(skeleton)
            return {"x": fn(skeleton, b), "skeleton unchanged": unchanged(skeleton, snap)}
        return case

    def rig_case(name):
        def case(fn):
            skeleton, _, _, r = rig(name)
            skeleton = reference.copy_skeleton_at(skeleton, random_pose(np.random.default_rng(3), skeleton))
            b = r.ik_constraints if r.ik_constraints.size else np.arange(len(skeleton))
            return fn(skeleton, b)
        return case

    cases = {}
    for seed in range(5 * scale):
        m = 2 + seed % 8
        cases[f"random_skeleton(seed={seed}, m={m}), 5 random bones with repeats"] = random_case(
            seed, m, 5)
    cases["random_skeleton(seed=50, m=6), all bones"] = random_case(50, 6)
    cases["random_skeleton(seed=51, m=4), b as a list of 3"] = random_case(51, 4, 3, True)
    cases["random_skeleton(seed=52, m=3), b empty"] = random_case(52, 3, 0)
    for name in ("hand", "tentacle"):
        cases[f"rig {name}, ik constraints"] = rig_case(name)
    return cases


def battery_catmull_rom(scale):
    def keys_of(seed, n, uniform=False, lists=False):
        rng = np.random.default_rng(seed)
        steps = np.ones(n) if uniform else rng.uniform(0.1, 2.0, n)
        times = rng.uniform(-1, 1) + np.concatenate([[0], np.cumsum(steps[1:])])
        values = rng.uniform(-180, 180, size=(n, 3))
        return [(float(t), v.tolist() if lists else v.copy()) for t, v in zip(times, values)]

    def query_times(keys, seed):
        rng = np.random.default_rng(seed)
        t0, t1 = keys[0][0], keys[-1][0]
        times = [t0 - 0.5, t0 - 10, t1 + 0.5, t1 + 10] + [t for t, _ in keys]
        if len(keys) > 1:
            times += [(a[0] + b[0]) / 2 for a, b in zip(keys, keys[1:])]
            times += list(rng.uniform(t0, t1, 7))
        return times

    def sweep(seed, n, **options):
        def case(fn):
            keys = keys_of(seed, n, **options)
            pristine = keys_of(seed, n, **options)
            out = np.array([fn(keys, t) for t in query_times(keys, seed)])
            same = all(ta == tb and np.array_equal(va, vb)
                       for (ta, va), (tb, vb) in zip(keys, pristine))
            return {"p(t)": out, "keyframes unchanged": same}
        return case

    def rig_case(fn):
        _, _, _, r = rig("tentacle")
        keys = r.fk_anim[0]
        return np.array([fn(keys, t) for t in np.linspace(-0.5, r.duration + 0.5, 23)])

    cases = {}
    for seed in range(4 * scale):
        n = 2 + seed % 6
        cases[f"{n} keys, uneven times (seed {seed})"] = sweep(seed, n, lists=seed % 2 == 1)
    cases["5 keys, times one second apart"] = sweep(40, 5, uniform=True)
    cases["one key"] = sweep(41, 1)
    cases["tentacle rig, bone 0 animation"] = rig_case
    cases["no keys -> ValueError"] = lambda fn: fn([], 0.5)
    cases["equal times -> ValueError"] = lambda fn: fn(
        [(0.0, [0, 0, 0]), (1.0, [1, 2, 3]), (1.0, [4, 5, 6])], 0.5)
    cases["decreasing times -> ValueError"] = lambda fn: fn(
        [(0.0, [0, 0, 0]), (2.0, [1, 2, 3]), (1.0, [4, 5, 6])], 0.5)
    return cases


def battery_lbs(scale):
    def random_case(seed, m, n=25, share=False, nan=True):
        def case(fn):
            rng = np.random.default_rng(seed)
            skeleton = random_skeleton(rng, m, weighted_probability=0.7)
            if share:  # two bones on one column
                weighted = [b for b in skeleton if b.weight_index >= 0]
                if len(weighted) >= 2:
                    weighted[1].weight_index = weighted[0].weight_index
            k = max([b.weight_index for b in skeleton] + [-1]) + 1
            T = reference.forward_kinematics(reference.copy_skeleton_at(skeleton, random_pose(rng, skeleton)))
            if nan:
                for j, bone in enumerate(skeleton):
                    if bone.weight_index == -1:
                        T[j] = np.nan
            V = rng.normal(size=(n, 3))
            W = rng.uniform(0, 1, size=(n, k))
            copies = (V.copy(), T.copy(), W.copy())
            U = fn(V, skeleton, T, W)
            same = all(np.array_equal(x, y, equal_nan=True) for x, y in zip((V, T, W), copies))
            return {"U": U, "inputs unchanged": same}
        return case

    def rig_case(name):
        def case(fn):
            skeleton, V, W, _ = rig(name)
            T = reference.forward_kinematics(reference.copy_skeleton_at(
                skeleton, random_pose(np.random.default_rng(5), skeleton)))
            return fn(V[::40], skeleton, T, W[::40])
        return case

    cases = {}
    for seed in range(5 * scale):
        m = 2 + seed % 7
        cases[f"random_skeleton(seed={seed}, m={m}), unnormalised W, NaN T for unweighted"] = \
            random_case(seed, m)
    cases["random_skeleton(seed=60, m=6), two bones share a column"] = random_case(60, 6, share=True)
    for name in ("robot-arm", "hand"):
        cases[f"rig {name}, every 40th vertex"] = rig_case(name)
    return cases


def battery_copy_skeleton_at(scale):
    def describe(skeleton):
        return np.concatenate([np.concatenate([[b.parent_index, b.weight_index, b.length],
                                               np.ravel(b.rest_T), b.xzx, b.xzx_min, b.xzx_max])
                               for b in skeleton])

    def random_case(seed, m, as_list=False):
        def case(fn):
            rng = np.random.default_rng(seed)
            skeleton = random_skeleton(rng, m)
            skeleton = reference.copy_skeleton_at(skeleton, random_pose(rng, skeleton))
            A = rng.uniform(-180, 180, 3 * m)
            A_given = A.tolist() if as_list else A.copy()
            snap = snapshot(skeleton)
            out = fn(skeleton, A_given)
            record = {
                "bones": describe(out),
                "all Bone": all(isinstance(b, kinlib.Bone) for b in out),
                "new Bone objects": not any(o is s for o in out for s in skeleton),
                "skeleton unchanged": unchanged(skeleton, snap),
                "A unchanged": bool(np.array_equal(A_given, A)),
                "no array shared with skeleton or A": not any(
                    shares(x, bone_arrays(skeleton) + ([A_given] if not as_list else []))
                    for x in bone_arrays(out)),
            }
            for bone in out:  # edit the copy: the input must not follow
                bone.xzx[...] = 12345.0
                bone.rest_T[0, 3] += 1.0
            record["editing the copy leaves the input"] = (unchanged(skeleton, snap)
                                                           and np.array_equal(A_given, A))
            return record
        return case

    def wrong_length(delta):
        def case(fn):
            skeleton = skeleton_of(70, 4)
            return fn(skeleton, np.zeros(12 + delta))
        return case

    cases = {}
    for seed in range(4 * scale):
        m = 1 + seed % 8
        cases[f"random_skeleton(seed={seed}, m={m}), A array"] = random_case(seed, m)
    cases["random_skeleton(seed=71, m=5), A list"] = random_case(71, 5, as_list=True)
    cases["4 bones, 11 angles -> ValueError"] = wrong_length(-1)
    cases["4 bones, 15 angles -> ValueError"] = wrong_length(3)
    return cases


def battery_objective(scale):
    def random_case(seed, m, k, as_lists=False):
        def case(fn):
            rng = np.random.default_rng(seed)
            skeleton = random_skeleton(rng, m)
            for bone in skeleton:  # own angles, which the energy must ignore
                bone.xzx = rng.uniform(-90, 90, 3)
            b = rng.integers(0, m, size=k)
            xb0 = rng.normal(size=3 * k)
            As = [np.zeros(3 * m), random_pose(rng, skeleton), rng.uniform(-400, 400, 3 * m)]
            snap, xb0_copy = snapshot(skeleton), xb0.copy()
            if as_lists:
                f, grad_f, proj_z = fn(skeleton, b.tolist(), xb0.tolist())
            else:
                f, grad_f, proj_z = fn(skeleton, b, xb0)
            record = {"f": np.array([f(A.copy()) for A in As]),
                      "grad": np.array([grad_f(A.copy()) for A in As])}
            projected, kept, fresh = [], True, True
            for A in As + [rng.uniform(-400, 400, 3 * m)]:
                given = A.copy()
                P = proj_z(given)
                projected.append(np.array(P, dtype=float))
                kept &= bool(np.array_equal(given, A))
                fresh &= not shares(P, [given])
            record.update({"proj": np.array(projected), "proj leaves A unchanged": kept,
                           "proj returns a new array": fresh,
                           "skeleton unchanged": unchanged(skeleton, snap),
                           "xb0 unchanged": bool(np.array_equal(xb0, xb0_copy))})
            return record
        return case

    def rig_case(fn):
        skeleton, _, _, r = rig("hand")
        rng = np.random.default_rng(9)
        b = r.ik_constraints
        target = reference.transformed_tips(reference.copy_skeleton_at(skeleton, random_pose(rng, skeleton)), b)
        f, grad_f, proj_z = fn(skeleton, b, target)
        A = random_pose(rng, skeleton)
        return {"f": f(A), "grad": grad_f(A), "proj": proj_z(rng.uniform(-400, 400, A.size))}

    cases = {}
    for seed in range(3 * scale):
        m, k = 2 + seed % 5, 1 + seed % 3
        cases[f"random_skeleton(seed={seed}, m={m}), {k} effectors, own xzx nonzero"] = \
            random_case(seed, m, k)
    cases["random_skeleton(seed=80, m=4), b and xb0 as lists"] = random_case(80, 4, 2, True)
    cases["rig hand, its ik constraints"] = rig_case
    return cases


def battery_jacobian(scale):
    def random_case(seed, m, k):
        def case(fn):
            skeleton, rng = posed(seed, m, False)
            b = rng.integers(0, m, size=k)
            snap = snapshot(skeleton)
            return {"J": fn(skeleton, b), "skeleton unchanged": unchanged(skeleton, snap)}
        return case

    def rig_case(name):
        def case(fn):
            skeleton, _, _, r = rig(name)
            skeleton = reference.copy_skeleton_at(skeleton, random_pose(np.random.default_rng(4), skeleton))
            b = r.ik_constraints if r.ik_constraints.size else np.array([len(skeleton) - 1])
            return fn(skeleton, b)
        return case

    cases = {}
    for seed in range(4 * scale):
        m, k = 1 + seed % 7, 1 + seed % 3
        cases[f"random_skeleton(seed={seed}, m={m}), random pose, {k} effectors"] = \
            random_case(seed, m, k)
    for name in ("hand", "desk-lamp"):
        cases[f"rig {name}, random pose"] = rig_case(name)
    return cases


def battery_line_search(scale):
    def quadratic(c):
        c = np.asarray(c, dtype=float)
        return lambda z: float(np.sum((np.asarray(z) - c) ** 2))

    def box(lo, hi):
        return lambda z: np.clip(np.asarray(z, dtype=float), lo, hi)

    def identity(z):
        return np.array(z, dtype=float)

    def search(make):
        def case(fn):
            f, proj_z, z, dz, max_step = make()
            z_copy, dz_copy = z.copy(), dz.copy()
            sigma = fn(f, proj_z, z, dz, max_step)
            try:
                descends = f(proj_z(z_copy + float(sigma) * dz_copy)) < f(z_copy)
            except (TypeError, ValueError):
                descends = False
            return {"sigma": Step(sigma, max_step, descends),
                    "z unchanged": bool(np.array_equal(z, z_copy)),
                    "dz unchanged": bool(np.array_equal(dz, dz_copy))}
        return case

    def downhill(seed):
        rng = np.random.default_rng(seed)
        c = rng.normal(size=4)
        z = rng.normal(size=4)
        return quadratic(c), identity, z, -2 * (z - c), 10000

    def ik(uphill):
        def make():
            skeleton, _, _, r = rig("desk-lamp")
            rng = np.random.default_rng(11)
            target = reference.transformed_tips(reference.copy_skeleton_at(skeleton, random_pose(rng, skeleton)),
                                        r.ik_constraints)
            f, grad_f, proj_z = reference.end_effectors_objective_and_gradient(
                skeleton, r.ik_constraints, target)
            z = np.zeros(3 * len(skeleton))
            g = grad_f(z)
            return f, proj_z, z, (g if uphill else -g), 10000
        return make

    c = np.array([3.0, -2.0])
    cases = {}
    for seed in range(3 * scale):
        cases[f"quadratic, dz = -grad, max_step 1e4 (seed {seed})"] = search(
            lambda seed=seed: downhill(seed))
    cases["quadratic, dz = c - z, max_step 1 (the first step works)"] = search(
        lambda: (quadratic(c), identity, np.zeros(2), c.copy(), 1.0))
    cases["quadratic, dz = +grad (uphill: no step lowers f)"] = search(
        lambda: (quadratic(c), identity, np.zeros(2), -2 * c, 100.0))
    cases["constant f (no step lowers f strictly)"] = search(
        lambda: ((lambda z: 1.0), identity, np.zeros(3), np.ones(3), 8.0))
    cases["(z - 1e-4)^2 from 0, max_step 1e4: needs 26 halvings"] = search(
        lambda: (quadratic([1e-4]), identity, np.zeros(1), np.ones(1), 10000.0))
    # (z - c)^2 from 0 along +1 first drops below f(0) at sigma = c = max_step / 2^k:
    # k = 48 lies within the reference's 64 halvings but beyond a cap of 30 or 40,
    # k = 69 beyond 64 but within a cap of 100; the spec allows either answer there.
    for k in (48, 69):
        cases[f"(z - 1e4/2^{k})^2 from 0, max_step 1e4: needs {k} halvings (cap-dependent)"] = \
            search(lambda k=k: (quadratic([1e4 * 2.0 ** -k]), identity, np.zeros(1),
                                np.ones(1), 10000.0))
    cases["f lower outside the box only: z on the bound, dz outward"] = search(
        lambda: (quadratic([3.0]), box(0.0, 1.0), np.ones(1), np.ones(1), 2.0))
    cases["f lower beyond the box, z inside, dz outward"] = search(
        lambda: (quadratic([0.9, 5.0]), box([-1.0, -1.0], [1.0, 1.0]), np.zeros(2),
                 np.array([1.0, 10.0]), 64.0))
    cases["IK energy of desk-lamp, dz = -grad"] = search(ik(False))
    cases["IK energy of desk-lamp, dz = +grad (uphill)"] = search(ik(True))
    return cases


def battery_pgd(scale):
    def quadratic_problem(seed, n=6):
        rng = np.random.default_rng(seed)
        c = rng.uniform(-3, 3, n)
        lo = np.where(rng.random(n) < 0.5, -1.0, -np.inf)
        hi = np.where(rng.random(n) < 0.5, 1.0, np.inf)
        f = lambda z: float(np.sum((np.asarray(z) - c) ** 2))  # noqa: E731
        grad_f = lambda z: 2 * (np.asarray(z) - c)  # noqa: E731
        proj_z = lambda z: np.clip(np.asarray(z, dtype=float), lo, hi)  # noqa: E731
        return f, grad_f, proj_z, np.zeros(n)

    def ik_problem(name_or_seed):
        if isinstance(name_or_seed, str):
            skeleton, _, _, r = rig(name_or_seed)
            b = r.ik_constraints
            rng = np.random.default_rng(12)
        else:
            rng = np.random.default_rng(name_or_seed)
            skeleton = random_skeleton(rng, 5)
            b = rng.integers(0, 5, size=2)
        target = reference.transformed_tips(reference.copy_skeleton_at(skeleton, random_pose(rng, skeleton)), b)
        f, grad_f, proj_z = reference.end_effectors_objective_and_gradient(skeleton, b, target)
        return f, grad_f, proj_z, random_pose(rng, skeleton)

    def descent(make, iters):
        def case(fn):
            f, grad_f, proj_z, z = make()
            z_copy = z.copy()
            out = fn(f, grad_f, proj_z, iters, z)
            return {"z": out, "z unchanged": bool(np.array_equal(z, z_copy)),
                    "returns a new array": not shares(out, [z])}
        return case

    cases = {}
    for seed in range(2 * scale):
        for iters in (1, 3):
            cases[f"quadratic in a box (seed {seed}), {iters} iterations"] = descent(
                lambda seed=seed: quadratic_problem(seed), iters)
    cases["quadratic in a box (seed 20), 0 iterations"] = descent(
        lambda: quadratic_problem(20), 0)
    cases["quadratic, start at the minimum (zero gradient), 5 iterations"] = descent(
        lambda: (lambda z: float(np.sum(np.asarray(z) ** 2)), lambda z: 2 * np.asarray(z),
                 lambda z: np.array(z, dtype=float), np.zeros(3)), 5)
    cases["IK random_skeleton(seed=30, m=5), 4 iterations"] = descent(lambda: ik_problem(30), 4)
    cases["IK rig desk-lamp, 5 iterations"] = descent(lambda: ik_problem("desk-lamp"), 5)
    return cases


BATTERIES = {
    "euler_angles_to_transform": battery_euler,
    "forward_kinematics": battery_forward_kinematics,
    "transformed_tips": battery_transformed_tips,
    "catmull_rom_interpolation": battery_catmull_rom,
    "linear_blend_skinning": battery_lbs,
    "copy_skeleton_at": battery_copy_skeleton_at,
    "end_effectors_objective_and_gradient": battery_objective,
    "kinematics_jacobian": battery_jacobian,
    "line_search": battery_line_search,
    "projected_gradient_descent": battery_pgd,
}


# ---------------------------------------------------------------------------
# Submissions
# ---------------------------------------------------------------------------

def load_submission(text, filename="<submission>"):
    namespace = {"__name__": "submission"}
    exec(compile(text, filename, "exec"), namespace)  # noqa: S102 - our own corpus
    missing = [name for name in NAMES if not callable(namespace.get(name))]
    if missing:
        raise ValueError(f"{filename}: does not define {missing}")
    return namespace


def isolate(namespace, name):
    """The submission's ``name`` with the names it builds on the reference's (as the grader)."""
    for other in reference.BUILDS_ON[name]:
        namespace[other] = getattr(reference, other)
    return namespace[name]


class Checker:
    def __init__(self, scale=1):
        self.scale = scale
        self._batteries, self._reference = {}, {}

    def battery(self, name):
        if name not in self._batteries:
            self._batteries[name] = BATTERIES[name](self.scale)
        return self._batteries[name]

    def reference(self, name):
        if name not in self._reference:
            self._reference[name] = {label: run_case(case, getattr(reference, name))
                                     for label, case in self.battery(name).items()}
        return self._reference[name]

    def check(self, fn, name, mode="isolated"):
        """(all agree?, [(label, problem or None, max diff)]) of ``fn`` against the reference."""
        tol = TOLERANCES.get(name, TOL)
        key_tol = KEY_TOLERANCES.get(mode, {})
        rows = []
        seconds = CASE_SECONDS_BY_TARGET.get(name, CASE_SECONDS)
        for label, case in self.battery(name).items():
            got = run_case(case, fn, seconds)
            problem, diff = compare(self.reference(name)[label], got, tol, key_tol)
            rows.append((label, problem, diff))
        return all(p is None for _, p, _ in rows), rows


def summary(rows, agree):
    if agree:
        worst = max((d for _, _, d in rows), default=0.0)
        return f"agrees (max diff {worst:.2g})"
    bad = [(label, problem) for label, problem, _ in rows if problem]
    label, problem = bad[0]
    more = f"; +{len(bad) - 1} more case(s)" if len(bad) > 1 else ""
    return f"differs ({problem}; on: {label}{more})"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("names", nargs="*", help="only snippets whose file stem contains one of these")
    parser.add_argument("--scale", type=int, default=1, help="multiply the random cases")
    parser.add_argument("-v", "--verbose", action="store_true", help="print every case")
    args = parser.parse_args(argv)
    checker = Checker(args.scale)
    started = time.perf_counter()
    failures = []

    def wanted(stem):
        return not args.names or any(n in stem for n in args.names)

    if wanted("base_solution"):
        print("base_solution.py")
        for mode in ("isolated", "chained"):
            for name in NAMES:
                namespace = load_submission(build.submission_text(), str(build.BASE))
                fn = isolate(namespace, name) if mode == "isolated" else namespace[name]
                agree, rows = checker.check(fn, name, mode)
                print(f"  {mode:8s} {name:38s} {summary(rows, agree)}")
                if not agree:
                    failures.append(f"base_solution {mode} {name}")
                if args.verbose:
                    for row in rows:
                        print(f"      {row[0]}: {row[1] or f'ok ({row[2]:.2g})'}")

    for kind in build.KINDS:
        print(kind)
        for path in build.snippets(kind):
            if not wanted(path.stem):
                continue
            name = build.validate(path)
            t0 = time.perf_counter()
            namespace = load_submission(build.submission_text(path), str(path))
            agree, rows = checker.check(isolate(namespace, name), name)
            ok = agree if kind == "alternatives" else not agree
            mark = "ok " if ok else "BAD"
            print(f"  {mark} {path.stem:44s} [{name}] {summary(rows, agree)}"
                  f" ({time.perf_counter() - t0:.1f} s)")
            if args.verbose:
                for row in rows:
                    print(f"      {row[0]}: {row[1] or f'ok ({row[2]:.2g})'}")
            if not ok:
                failures.append(f"{kind}/{path.name}")
    print(f"{time.perf_counter() - started:.1f} s;",
          "all as expected" if not failures else f"NOT as expected: {', '.join(failures)}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
