"""Benchmark: forward kinematics, linear blend skinning and the hand's view update.

Run with ``python tests/benchmarks/bench_kinematics.py [--quick]`` (about
30 s; ``make bench`` runs it with the others). Prints a table and writes
build/bench/kinematics.json. Rows (see bench_rows.py for the format):

1. reference ``forward_kinematics`` per call on each rig, and batched FK
   (``autograder.lab.batched``) per pose over 1000 poses;
2. numpy's copy bandwidth, then linear blend skinning on 10k to 1M vertices
   (the reference, ``BoneMajorSkin``, the sparse paths), in bytes per second;
   target for the two fast paths: at 1M vertices >= 0.3x the copy bandwidth;
3. the kernel-side cost of ``RigView.show_pose`` on the hand.

Skinning times are the least of several runs.
Design notes: docs/internals.md, section tests/benchmarks/bench_kinematics.py.
"""
import argparse
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parents[1])]

import kinlib  # noqa: E402
from autograder import reference  # noqa: E402
from autograder.lab.batched import (BoneMajorSkin, SparseSkin, forward_kinematics_batched,  # noqa: E402
                                    linear_blend_skinning_sparse)
from bench_rows import best_seconds, row, run_module  # noqa: E402
from kinlib.random_skeleton import random_pose  # noqa: E402

N_POSES = 1000
VERTICES = (10_000, 100_000, 1_000_000)
BONES = 20                 # the hand's 20 bones (weight_index j for bone j)
INFLUENCES = 4
COPY_BYTES = 200 * 2**20
BANDWIDTH_FRACTION = 0.3   # target: LBS at 1M vertices >= 0.3x the copy bandwidth


def fk_rows(rng, quick):
    rows = []
    poses = 50 if quick else N_POSES
    for name in kinlib.BUNDLED_RIGS:
        skeleton = kinlib.bundled_rig(name).skeleton
        A = np.array([random_pose(rng, skeleton) for _ in range(poses)])
        posed = [reference.copy_skeleton_at(skeleton, a) for a in A]
        expected = np.array([reference.forward_kinematics(p) for p in posed])
        assert np.abs(forward_kinematics_batched(skeleton, A) - expected).max() <= 1e-12, name
        one = best_seconds(lambda: reference.forward_kinematics(posed[0]), 20 if quick else 300)
        batched = best_seconds(lambda: forward_kinematics_batched(skeleton, A), 3 if quick else 10)
        rows.append(row("FK", f"{name} ({len(skeleton)} bones): reference, one pose", 1e6 * one, "us"))
        rows.append(row("FK", f"{name}: batched, {poses} poses at once, per pose", 1e6 * batched / poses,
                        "us", speedup=one * poses / batched))
    return rows


def copy_bandwidth(quick):
    """Bytes per second (read + written) of ``np.copyto`` on a 200 MB float64 array."""
    source = np.ones((COPY_BYTES // 8) // (10 if quick else 1))
    target = np.empty_like(source)
    return 2 * source.nbytes / best_seconds(lambda: np.copyto(target, source), 10)


def lbs_rows(rng, quick):
    bandwidth = copy_bandwidth(quick)
    rows = [row("LBS", "numpy copy bandwidth (np.copyto, read + written)", bandwidth / 1e9, "GB/s")]
    skeleton = kinlib.bundled_rig("hand").skeleton
    assert len(skeleton) == BONES and [b.weight_index for b in skeleton] == list(range(BONES))
    T = reference.forward_kinematics(reference.copy_skeleton_at(skeleton, random_pose(rng, skeleton)))
    for n in VERTICES[:1] if quick else VERTICES:
        repeat = 2 if quick else max(15, 300_000 // n)
        V = rng.standard_normal((n, 3)) * 0.1
        W = rng.random((n, BONES))
        W /= W.sum(axis=1, keepdims=True)
        indices = np.argpartition(rng.random((n, BONES)), INFLUENCES, axis=1)[:, :INFLUENCES]
        weights = rng.random((n, INFLUENCES))
        weights /= weights.sum(axis=1, keepdims=True)
        W4 = np.zeros((n, BONES))
        np.put_along_axis(W4, indices, weights, axis=1)
        dense_skin, limited_skin = BoneMajorSkin(V, skeleton, W), BoneMajorSkin(V, skeleton, W4)
        U, U4 = reference.linear_blend_skinning(V, skeleton, T, W), reference.linear_blend_skinning(V, skeleton, T, W4)
        assert np.abs(dense_skin.pose(T) - U).max() <= 1e-12, n
        assert np.abs(limited_skin.pose(T) - U4).max() <= 1e-12, n
        assert np.abs(linear_blend_skinning_sparse(V, T, indices, weights) - U4).max() <= 1e-12, n
        sparse_skin = SparseSkin(V, indices, weights)
        assert np.abs(sparse_skin.pose(T) - U4).max() <= 1e-12, n
        cases = (
            ("dense W, reference", lambda: reference.linear_blend_skinning(V, skeleton, T, W), W.nbytes, False),
            ("dense W, BoneMajorSkin", lambda: dense_skin.pose(T), W.nbytes, True),
            ("4 influences, reference (dense W)", lambda: reference.linear_blend_skinning(V, skeleton, T, W4),
             W4.nbytes, False),
            ("4 influences, BoneMajorSkin (dense W)", lambda: limited_skin.pose(T), W4.nbytes, True),
            ("4 influences, sparse (indices + weights), per call",
             lambda: linear_blend_skinning_sparse(V, T, indices, weights),
             indices.nbytes + weights.nbytes, True),
            ("4 influences, SparseSkin (indices + weights, set up once)",
             lambda: sparse_skin.pose(T), indices.nbytes + weights.nbytes, True),
        )
        for case, function, weight_bytes, fast in cases:
            seconds = best_seconds(function, repeat)
            moved = V.nbytes + weight_bytes + V.nbytes          # U is as big as V
            fraction = moved / seconds / bandwidth
            target = met = None
            if n == VERTICES[-1] and fast:      # the reference is written to be read, not to be fast
                target, met = f">= {BANDWIDTH_FRACTION}x copy", fraction >= BANDWIDTH_FRACTION
            rows.append(row("LBS", f"{case}, n = {n:,}", moved / seconds / 1e9, "GB/s", target, met,
                            note=f"{fraction:.2f}x copy, {1e3 * seconds:.1f} ms", seconds=seconds,
                            bytes=moved, fraction_of_copy=fraction, vertices=n, fast_path=fast))
    return rows


def view_rows(rng, quick):
    """Kernel-side cost of one RigView.show_pose on the hand (pose -> buffers)."""
    from kinlib.views.rig_view import RigView
    from kinlib.workbook import use

    import autograder.reference
    use(autograder.reference)
    rig = kinlib.bundled_rig("hand")
    view = RigView(rig)
    poses = [random_pose(rng, rig.skeleton) for _ in range(5 if quick else 50)]
    view.show_pose(poses[0])                          # warm-up
    best = min(best_seconds(lambda: view.show_pose(A), 1) for A in poses)
    assert view.message == "", view.message
    return [row("view", "hand: RigView.show_pose, kernel side (reference FK + LBS -> buffers)",
                1e3 * best, "ms", note=f"best of {len(poses)} poses")]


def measure(quick: bool = False) -> list[dict]:
    """All rows of this benchmark (``quick``: fewer poses, 10k vertices only, a 20 MB copy)."""
    rng = np.random.default_rng(0)
    return fk_rows(rng, quick) + lbs_rows(rng, quick) + view_rows(rng, quick)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a smoke run (seconds)")
    run_module("kinematics", measure, parser.parse_args().quick)
