"""Benchmark: forward kinematics, skinning and the interactive IK step.

Run with ``python tests/benchmarks/bench_kinematics.py`` (20-60 s).
Prints a table and writes build/bench/kinematics.json with

1. reference ``forward_kinematics``, microseconds per call, on each bundled rig;
2. FK over N = 1000 poses: ``autograder.batched.forward_kinematics_batched``
   against N reference calls (checked equal to 1e-12 first);
3. reference ``linear_blend_skinning`` on 10k, 100k and 1M random vertices
   with 20 bones, dense weights and 4 influences per vertex (the latter
   also with ``linear_blend_skinning_sparse``), in seconds and bytes per
   second (arrays read + written), next to numpy's copy bandwidth;
4. kernel-side cost of ``RigView.show_pose`` on the hand, and the IK
   warm-start step of the drag-to-IK demo: one target moved by 1 cm, five
   iterations of projected gradient descent or Levenberg-Marquardt.
   Target: >= 20 updates per second.

On a busy machine (load average printed first) the reference skinning rows
can be several times slower: its small ``V @ R.T`` products run on OpenBLAS
threads that wait for the busy core. ``OPENBLAS_NUM_THREADS=1`` steadies them.
"""
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

import kinlib  # noqa: E402
from autograder import reference as R  # noqa: E402
from autograder.batched import forward_kinematics_batched, linear_blend_skinning_sparse  # noqa: E402
from autograder.solvers import IKProblem, gradient_descent, levenberg_marquardt  # noqa: E402
from kinlib.random_skeleton import random_pose  # noqa: E402

N_POSES = 1000
VERTICES = (10_000, 100_000, 1_000_000)
BONES = 20                 # the hand's 20 bones (weight_index j for bone j)
INFLUENCES = 4
COPY_BYTES = 200 * 2**20
IK_ITERATIONS = 5
IK_MOVE = 0.01             # 1 cm, the rigs being in metres
TARGET_UPDATES_PER_S = 20


def seconds(function, repeat, statistic=np.median):
    """Median (or ``statistic``) wall time of ``repeat`` calls of ``function()``, after a warm-up."""
    function()
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return float(statistic(times))


def bench_fk(rng):
    """Sections 1 and 2: per call, and N poses batched vs looped."""
    rows = {}
    for name in kinlib.BUNDLED_RIGS:
        skeleton = kinlib.bundled_rig(name).skeleton
        A = np.array([random_pose(rng, skeleton) for _ in range(N_POSES)])
        posed = [R.copy_skeleton_at(skeleton, a) for a in A]
        reference = np.array([R.forward_kinematics(p) for p in posed])
        assert np.abs(forward_kinematics_batched(skeleton, A) - reference).max() <= 1e-12, name
        one = seconds(lambda: R.forward_kinematics(posed[0]), 2000)
        looped = seconds(lambda: [R.forward_kinematics(p) for p in posed], 3)
        batched = seconds(lambda: forward_kinematics_batched(skeleton, A), 10)
        rows[name] = {"bones": len(skeleton), "reference_us_per_call": 1e6 * one,
                      "looped_us_per_pose": 1e6 * looped / N_POSES,
                      "batched_us_per_pose": 1e6 * batched / N_POSES, "speedup": looped / batched}
    return rows


def copy_bandwidth():
    """Bytes per second (read + written) of ``np.copyto`` on a 200 MB float64 array."""
    source = np.ones(COPY_BYTES // 8)
    target = np.empty_like(source)
    return 2 * source.nbytes / seconds(lambda: np.copyto(target, source), 10, np.min)


def bench_lbs(rng):
    """Section 3: dense and 4-influence skinning, seconds and bytes per second."""
    skeleton = kinlib.bundled_rig("hand").skeleton
    assert len(skeleton) == BONES and [b.weight_index for b in skeleton] == list(range(BONES))
    T = R.forward_kinematics(R.copy_skeleton_at(skeleton, random_pose(rng, skeleton)))
    rows = {}
    for n in VERTICES:
        repeat = max(3, 200_000 // n)
        V = rng.standard_normal((n, 3)) * 0.1
        W = rng.random((n, BONES))
        W /= W.sum(axis=1, keepdims=True)
        indices = np.argpartition(rng.random((n, BONES)), INFLUENCES, axis=1)[:, :INFLUENCES]
        weights = rng.random((n, INFLUENCES))
        weights /= weights.sum(axis=1, keepdims=True)
        W4 = np.zeros((n, BONES))
        np.put_along_axis(W4, indices, weights, axis=1)
        U4 = R.linear_blend_skinning(V, skeleton, T, W4)
        assert np.abs(linear_blend_skinning_sparse(V, T, indices, weights) - U4).max() <= 1e-12, n
        out = V.nbytes                              # U is as big as V
        cases = {
            "dense W, reference": (lambda: R.linear_blend_skinning(V, skeleton, T, W), W.nbytes),
            "4 influences, reference (dense W)": (lambda: R.linear_blend_skinning(V, skeleton, T, W4),
                                                  W4.nbytes),
            "4 influences, sparse": (lambda: linear_blend_skinning_sparse(V, T, indices, weights),
                                     indices.nbytes + weights.nbytes),
        }
        for case, (function, weight_bytes) in cases.items():
            best = seconds(function, repeat, np.min)   # throughput: the least disturbed run
            moved = V.nbytes + weight_bytes + out
            rows.setdefault(case, {})[n] = {"seconds": best, "bytes": moved,
                                            "bytes_per_s": moved / best}
    return rows


def bench_interactive(rng):
    """Section 4: show_pose on the hand, and the IK step after a 1 cm drag."""
    from kinlib.views.rig_view import RigView
    from kinlib.workbook import use

    import autograder.reference
    use(autograder.reference)
    rig = kinlib.bundled_rig("hand")
    view = RigView(rig)
    poses = [random_pose(rng, rig.skeleton) for _ in range(50)]
    times = []
    for A in [poses[0]] + poses:             # the first call is a warm-up
        start = time.perf_counter()
        view.show_pose(A)
        times.append(time.perf_counter() - start)
    assert view.message == "", view.message
    show_pose_ms = 1e3 * float(np.median(times[1:]))

    scene = next(s for s in kinlib.ik_scenes() if s["name"] == "hand-reachable")
    solved = np.array(scene["optimum_angles"], dtype=float)
    targets = np.array(scene["targets"], dtype=float).reshape(-1, 3)
    ik = {}
    for name, solver in (("projected gradient descent", gradient_descent),
                         ("Levenberg-Marquardt", levenberg_marquardt)):
        times, before, after = [], [], []
        for effector in range(len(targets)):    # drag each target in turn, 1 cm along x
            moved = targets.copy()
            moved[effector, 0] += IK_MOVE
            problem = IKProblem(rig.skeleton, scene["effectors"], moved)
            start = time.perf_counter()
            run = solver(problem, IK_ITERATIONS, solved)
            times.append(time.perf_counter() - start)
            before.append(run.energies[0])
            after.append(run.energy)
        ms = 1e3 * float(np.median(times))
        ik[name] = {
            "ms_per_update": ms, "updates_per_s": 1e3 / ms,
            "energy_before": float(np.median(before)), "energy_after": float(np.median(after))}
    return show_pose_ms, ik


def main():
    load = os.getloadavg()[0]          # before we start: other work on the machine
    rng = np.random.default_rng(0)
    started = time.perf_counter()
    fk = bench_fk(rng)
    bandwidth = copy_bandwidth()
    lbs = bench_lbs(rng)
    show_pose_ms, ik = bench_interactive(rng)

    print(f"{os.cpu_count()} CPUs, numpy {np.__version__}, load average {load:.2f} at the start"
          f", OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}")
    print(f"\nforward kinematics (N = {N_POSES} poses for batched vs looped)")
    print(f"{'rig':10s} {'bones':>5s} {'us/call':>9s} {'looped us/pose':>15s} {'batched us/pose':>16s}"
          f" {'speed-up':>9s}")
    for name, row in fk.items():
        print(f"{name:10s} {row['bones']:5d} {row['reference_us_per_call']:9.1f}"
              f" {row['looped_us_per_pose']:15.1f} {row['batched_us_per_pose']:16.2f}"
              f" {row['speedup']:8.0f}x")
    print(f"\nlinear blend skinning, {BONES} bones (bytes: V + weights read, U written);"
          f" np.copyto bandwidth {bandwidth / 1e9:.2f} GB/s")
    print(f"{'case':34s} " + " ".join(f"{f'n = {n:,}':>20s}" for n in VERTICES))
    for case, by_n in lbs.items():
        print(f"{case:34s} " + " ".join(
            f"{r['seconds']:8.4f} s {r['bytes_per_s'] / 1e9:5.2f} GB/s" for r in by_n.values()))
    print(f"\nhand: RigView.show_pose (reference, kernel side) {show_pose_ms:.2f} ms median of 50")
    print(f"IK after a {100 * IK_MOVE:g} cm drag, {IK_ITERATIONS} iterations from the solved pose"
          f" (target >= {TARGET_UPDATES_PER_S} updates/s)")
    print(f"{'solver':28s} {'ms/update':>10s} {'updates/s':>10s} {'E before':>10s} {'E after':>10s}")
    for solver, row in ik.items():
        print(f"{solver:28s} {row['ms_per_update']:10.1f} {row['updates_per_s']:10.1f}"
              f" {row['energy_before']:10.2e} {row['energy_after']:10.2e}")
    total = time.perf_counter() - started
    print(f"\n(benchmark ran in {total:.0f} s)")

    out = REPO / "build" / "bench"
    out.mkdir(parents=True, exist_ok=True)
    rows = {"cpus": os.cpu_count(), "numpy": np.__version__, "load_average": load,
            "openblas_threads": os.environ.get("OPENBLAS_NUM_THREADS"), "forward_kinematics": fk,
            "copy_bytes_per_s": bandwidth, "linear_blend_skinning": lbs,
            "show_pose_ms": show_pose_ms, "ik_drag": ik,
            "target_updates_per_s": TARGET_UPDATES_PER_S, "seconds": total}
    (out / "kinematics.json").write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
