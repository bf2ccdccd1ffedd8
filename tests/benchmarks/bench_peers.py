"""Benchmark: our compiled IK against Robotics Toolbox for Python and Pinocchio.

Run with ``python tests/benchmarks/bench_peers.py [--quick]`` (``make bench``
runs it with the others). The peers come from the optional ``bench`` extra
(``pip install -e .[bench]``); without them their rows say so.
The same rigs are rebuilt as the peers' models (three revolute joints x, z, x
per bone), their tips asserted equal to our FK first. Per rig, 100 reachable
targets from the rest pose to E < 1e-10, limits on: ours
(``autograder.lab.native`` LM and GN with ``MULTI_START``), Robotics Toolbox
``ETS.ik_LM`` (single effector only) and Pinocchio's damped least squares.
Rows: median CPU time per solve (``time.thread_time``), success rate, median
iterations, ours ÷ Robotics Toolbox. Targets: ours ≤ RTB on robot-arm and
desk-lamp, ≤ 0.5 × RTB on the tentacle, the hand ≤ 5 ms, success 100 %.
Design notes (the models, the peers' settings): docs/internals.md, section tests/benchmarks/bench_peers.py.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parents[1])]

import kinlib  # noqa: E402
from autograder.lab import native  # noqa: E402
from autograder import reference  # noqa: E402
from autograder.reference.forward_kinematics import rigid_inverse  # noqa: E402
from bench_rows import row, run_module  # noqa: E402
from kinlib.random_skeleton import random_pose  # noqa: E402

RIGS = ("robot-arm", "desk-lamp", "tentacle", "hand")
SOLVED = 1e-10
TARGETS = 100
RATIO_TARGET = {"robot-arm": 1.0, "desk-lamp": 1.0, "tentacle": 0.5}
HAND_TARGET_MS = 5.0
FK_TOLERANCE = 1e-12
DEGREE = np.pi / 180


def effectors(rig):
    if rig.ik_constraints.size:
        return np.asarray(rig.ik_constraints, dtype=int)
    below = kinlib.children(rig.skeleton)
    return np.array([j for j in range(len(rig.skeleton)) if not below[j]])


def chain(skeleton, bone):
    """The bones from the root down to ``bone``."""
    bones = []
    while bone != -1:
        bones.append(bone)
        bone = skeleton[bone].parent_index
    return bones[::-1]


def _limits(skeleton):
    lower = np.concatenate([b.xzx_min for b in skeleton]).astype(float)
    upper = np.concatenate([b.xzx_max for b in skeleton]).astype(float)
    return lower, upper


# ---- Robotics Toolbox for Python ----

def rtb_model(skeleton, effector):
    """(ets, index): the chain root -> effector as an ETS; q = radians(z[index])."""
    from roboticstoolbox import ET

    lower, upper = _limits(skeleton)
    ets, index, previous_inverse = None, [], np.eye(4)
    for j in chain(skeleton, effector):
        rest = np.asarray(skeleton[j].rest_T, dtype=float)
        placement = previous_inverse @ rest          # rest_T_parent⁻¹ · rest_T_j (root: rest_T_j)
        parts = [ET.SE3(placement)]
        for angle, axis in ((3 * j + 2, ET.Rx), (3 * j + 1, ET.Rz), (3 * j, ET.Rx)):
            if lower[angle] == upper[angle]:
                parts.append(axis(lower[angle] * DEGREE))            # locked: a fixed rotation
            else:
                limits = [max(lower[angle], -180) * DEGREE, min(upper[angle], 180) * DEGREE]
                parts.append(axis(qlim=limits))
                index.append(angle)
        for part in parts:
            ets = part if ets is None else ets * part
        previous_inverse = rigid_inverse(rest)
    ets = ets * ET.tx(float(skeleton[effector].length))
    return ets, np.array(index)


def rtb_tip(ets, q):
    return np.asarray(ets.fkine(q).A)[:3, 3]


# ---- Pinocchio ----

def pinocchio_model(skeleton, b):
    """(model, frames, index): three revolute joints per bone, q = radians(z[index])."""
    import pinocchio as pin

    model = pin.Model()
    last_joint, index = {}, []
    lower, upper = _limits(skeleton)
    for j in kinlib.topological_order(skeleton):
        bone = skeleton[j]
        rest = np.asarray(bone.rest_T, dtype=float)
        if bone.parent_index == -1:
            parent, placement = 0, rest
        else:
            parent = last_joint[bone.parent_index]
            placement = rigid_inverse(np.asarray(skeleton[bone.parent_index].rest_T, dtype=float)) @ rest
        for step, (angle, joint) in enumerate(((3 * j + 2, pin.JointModelRX()), (3 * j + 1, pin.JointModelRZ()),
                                               (3 * j, pin.JointModelRX()))):
            se3 = pin.SE3(placement[:3, :3].copy(), placement[:3, 3].copy()) if step == 0 else pin.SE3.Identity()
            parent = model.addJoint(parent, joint, se3, f"bone{j}_angle{angle % 3 + 1}")
            index.append(angle)
        last_joint[j] = parent
    frames = []
    for e in b:
        placement = pin.SE3(np.eye(3), np.array([float(skeleton[e].length), 0.0, 0.0]))
        frames.append(model.addFrame(pin.Frame(f"tip{e}", last_joint[e], placement, pin.FrameType.OP_FRAME)))
    index = np.array(index)
    model.lowerPositionLimit = lower[index] * DEGREE
    model.upperPositionLimit = upper[index] * DEGREE
    return model, frames, index


def pinocchio_tips(model, data, frames, q):
    import pinocchio as pin

    pin.framesForwardKinematics(model, data, q)
    return np.concatenate([data.oMf[f].translation for f in frames])


def pinocchio_solve(model, data, frames, locked, targets, q0, iterations=200, damping=1e-6):
    """The damped-least-squares loop of Pinocchio's documentation, positions only, clamped."""
    import pinocchio as pin

    q = q0.copy()
    rows = 3 * len(frames)
    for k in range(iterations + 1):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        error = np.concatenate([data.oMf[f].translation for f in frames]) - targets
        if error @ error < SOLVED:
            return q, k, True
        if k == iterations:
            break
        J = np.vstack([pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED)[:3] for f in frames])
        J[:, locked] = 0.0
        dq = -J.T @ np.linalg.solve(J @ J.T + damping * np.eye(rows), error)
        q = np.clip(q + dq, model.lowerPositionLimit, model.upperPositionLimit)
    return q, iterations, False


# ---- the benchmark ----

def problems(rig, count, seed=0):
    rng = np.random.default_rng(seed)
    b = effectors(rig)
    return b, [reference.transformed_tips(reference.copy_skeleton_at(rig.skeleton, random_pose(rng, rig.skeleton)), b)
               for _ in range(count)]


def our_tips(skeleton, b, z):
    return reference.transformed_tips(reference.copy_skeleton_at(skeleton, z), b)


def check_models_match_our_fk(skeleton, b, rtb=None, pinocchio=None, poses=100):
    """Largest tip difference of each peer model from our FK on random poses (asserted <= 1e-12)."""
    rng = np.random.default_rng(1)
    worst = {"rtb": 0.0, "pinocchio": 0.0}
    for _ in range(poses):
        z = random_pose(rng, skeleton)
        ours = our_tips(skeleton, b, z)
        if rtb is not None:
            ets, index = rtb
            worst["rtb"] = max(worst["rtb"], np.abs(rtb_tip(ets, z[index] * DEGREE) - ours).max())
        if pinocchio is not None:
            model, data, frames, index = pinocchio
            worst["pinocchio"] = max(worst["pinocchio"],
                                     np.abs(pinocchio_tips(model, data, frames, z[index] * DEGREE) - ours).max())
    for peer, difference in worst.items():
        assert difference <= FK_TOLERANCE, f"the {peer} model's tips differ from our FK by {difference:.3g}"
    return worst


def timed(solve, targets, skeleton, b):
    """(median CPU ms, success fraction, median iterations) of ``solve(target) -> (z, iterations)``.

    Only the solve is timed; success (E < 1e-10 by our FK at the angles z) is checked after.
    One untimed warm-up solve first (first-call costs: caches, our random starts).
    """
    solve(targets[0])
    cpu, ok, iterations = [], 0, []
    for target in targets:
        start = time.thread_time()
        z, count = solve(target)
        cpu.append(time.thread_time() - start)
        ok += _energy(skeleton, b, z, target) < SOLVED
        iterations.append(count)
    return 1e3 * float(np.median(cpu)), ok / len(targets), float(np.median(iterations))


def peers_available():
    missing = []
    for module in ("roboticstoolbox", "pinocchio"):
        try:
            __import__(module)
        except ImportError:
            missing.append(module)
    return missing


def rig_rows(name, count):
    rig = kinlib.bundled_rig(name)
    skeleton = rig.skeleton
    b, targets = problems(rig, count)
    m = len(skeleton)
    rest = np.zeros(3 * m)
    group = f"peers {name}"
    rows = []
    missing = peers_available()
    rtb = pinocchio = None
    if "roboticstoolbox" not in missing and b.size == 1:
        rtb = rtb_model(skeleton, int(b[0]))
    if "pinocchio" not in missing:
        model, frames, index = pinocchio_model(skeleton, b)
        pinocchio = (model, model.createData(), frames, index)
    worst = check_models_match_our_fk(skeleton, b, rtb, pinocchio)

    solver = native.prepared(skeleton, b)
    z0 = solver.problem.project(rest)

    def ours(method):
        def solve(target):
            run = solver.solve(target, z0, method=method, iterations=100, converged=SOLVED, enough=SOLVED,
                               **native.MULTI_START)
            return run.angles, run.iterations
        return solve

    results = {}
    label = "compiled" if solver.native else "Python fallback: no C compiler"
    for method in ("LM", "GN"):
        ms, success, iterations = timed(ours(method), targets, skeleton, b)
        results[f"ours {method}"] = ms
        rows.append(row(group, f"ours {method} ({label}, multi-start): median CPU per solve", ms, "ms",
                        note=f"success {100 * success:.0f} %, median {iterations:g} iterations",
                        success=success, iterations=iterations))
        if name == "hand" and method == "LM":
            rows[-1].update(target=f"<= {HAND_TARGET_MS:g} ms", met=bool(ms <= HAND_TARGET_MS))
        if method == "LM":
            rows.append(row(group, f"ours LM: success ({count} reachable targets, from rest)", 100 * success, "%",
                            "= 100 %", success == 1.0))

    if rtb is not None:
        ets, index = rtb
        q0 = z0[index] * DEGREE

        def solve_rtb(target):
            Tep = np.eye(4)
            Tep[:3, 3] = target
            solution = ets.ik_LM(Tep, q0=q0, tol=SOLVED / 2, mask=[1, 1, 1, 0, 0, 0], joint_limits=True)
            z = z0.copy()
            z[index] = np.asarray(solution.q) / DEGREE
            return z, solution.iterations

        ms, success, iterations = timed(solve_rtb, targets, skeleton, b)
        results["rtb"] = ms
        rows.append(row(group, "Robotics Toolbox ik_LM (C++): median CPU per solve", ms, "ms",
                        note=f"success {100 * success:.0f} %, median {iterations:g} iterations; tips = ours within"
                             f" {worst['rtb']:.1g}", success=success, iterations=iterations))
        ratio = results["ours LM"] / ms
        target = RATIO_TARGET.get(name)
        rows.append(row(group, "ours LM / Robotics Toolbox ik_LM", ratio, "x",
                        None if target is None else f"<= {target:g}", None if target is None else ratio <= target))
    elif b.size > 1:
        rows.append(row(group, "Robotics Toolbox ik_LM", None, "ms", note=f"cannot: {b.size} effectors (one only)"))
    else:
        rows.append(row(group, "Robotics Toolbox ik_LM", None, "ms", note="not installed (pip install -e .[bench])"))

    if pinocchio is not None:
        model, data, frames, index = pinocchio
        q0 = z0[index] * DEGREE
        locked = model.lowerPositionLimit == model.upperPositionLimit

        def solve_pinocchio(target):
            q, iterations, _ = pinocchio_solve(model, data, frames, locked, target, q0)
            z = z0.copy()
            z[index] = q / DEGREE
            return z, iterations

        ms, success, iterations = timed(solve_pinocchio, targets, skeleton, b)
        rows.append(row(group, "Pinocchio FK + Jacobian (C++), damped least squares loop: median CPU", ms, "ms",
                        note=f"success {100 * success:.0f} % (from rest only), median {iterations:g} iterations;"
                             f" tips = ours within {worst['pinocchio']:.1g}", success=success, iterations=iterations))
        rows.append(row(group, "ours LM / Pinocchio loop", results["ours LM"] / ms, "x"))
    else:
        rows.append(row(group, "Pinocchio", None, "ms", note="not installed (pip install -e .[bench])"))
    return rows


def _energy(skeleton, b, z, target):
    r = our_tips(skeleton, b, z) - target
    return float(r @ r)


def measure(quick: bool = False) -> list[dict]:
    """All rows of this benchmark (``quick``: 5 targets per rig)."""
    rows = []
    for name in RIGS:
        rows += rig_rows(name, 5 if quick else TARGETS)
    return rows


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a smoke run (5 targets per rig)")
    run_module("peers", measure, parser.parse_args().quick)
