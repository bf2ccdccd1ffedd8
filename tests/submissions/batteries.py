"""The inputs the corpus checker calls each assignment function on: one battery each.

A battery maps a label to ``case(fn)``, which calls ``fn`` on fixed and random
inputs (``scale`` multiplies the random ones) and records what the checker
compares (``comparing.compare``): return values, side effects on the
arguments, shared memory. ``BATTERIES`` has one per assignment function.
"""
from __future__ import annotations

import numpy as np

import kinlib
from kinlib.random_skeleton import permute_bones, random_pose, random_skeleton
from autograder import reference
from comparing import Step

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
