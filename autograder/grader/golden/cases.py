"""The fixed cases behind the golden outputs, and how they are compared."""
from __future__ import annotations

import zlib
from pathlib import Path

import numpy as np

import kinlib
from autograder import reference

REPO = Path(__file__).resolve().parents[3]
GOLDEN_FILE = Path(__file__).with_name("reference_outputs.npz")
COURSE_RIGS = ("robot-arm", "ikea-lamp", "chimpanzee-hand")
COURSE_VERTEX_STRIDE = 50
PGD_ITERATIONS = 10

# Absolute tolerances of `check`. Everything is exact arithmetic on the same
# code, so only the last bits may differ between machines (BLAS, libm). A
# forward difference divides such differences by h = 1e-7, and gradient
# descent multiplies them by steps of up to 10000 over its iterations (on
# the unreachable targets a 1e-16 change moves the path by ~1e-4), hence the
# looser values there. These guard the reference against regressions; they
# are not the tolerances students are graded with (autograder/grader/cases).
TOLERANCES = {
    "euler_angles_to_transform": 1e-14,
    "forward_kinematics": 1e-12,
    "transformed_tips": 1e-12,
    "catmull_rom_interpolation": 1e-10,
    "linear_blend_skinning": 1e-12,
    "kinematics_jacobian": 1e-6,
    "objective": 1e-12,
    "gradient": 1e-5,
    "projection": 0.0,
    "line_search": 1e-9,
    "projected_gradient_descent": 1e-2,
    "projected_gradient_descent_energy": 1e-4,
    "target": 1e-12,   # IK targets: the tips of a pose, forward kinematics' arithmetic
}

EULER_CASES = np.array([
    [0, 0, 0], [90, 0, 0], [0, 90, 0], [0, 0, 90], [-90, 45, 30], [180, -180, 180],
    [360, 720, -360], [1e-7, -1e-7, 1e-7], [12.5, -73.25, 200.0], [-1e4, 3e3, 0.1],
], dtype=float)


def _rng(name: str) -> np.random.Generator:
    return np.random.default_rng(zlib.crc32(name.encode()))


def _random_pose(rng, skeleton) -> np.ndarray:
    """Angles within the limits (limits wider than ±120° are cut to ±120°)."""
    lower = np.maximum(np.concatenate([b.xzx_min for b in skeleton]), -120)
    upper = np.minimum(np.concatenate([b.xzx_max for b in skeleton]), 120)
    return rng.uniform(lower, upper)


def _keyframe_pose(rig, t) -> np.ndarray:
    return np.concatenate([reference.catmull_rom_interpolation(keys, t) if keys else bone.xzx
                           for bone, keys in zip(rig.skeleton, rig.fk_anim)])


def _effectors(rig) -> np.ndarray:
    if rig.ik_constraints.size:
        return rig.ik_constraints
    return np.array([len(rig.skeleton) - 1])


def rig_cases(name: str, rig, vertex_stride: int = 1) -> dict[str, np.ndarray]:
    """Reference outputs of all the assignment functions on one rig."""
    out = {}
    rng = _rng(name)
    skeleton, m = rig.skeleton, len(rig.skeleton)
    poses = {"rest": np.zeros(3 * m), "random": _random_pose(rng, skeleton)}
    if rig.duration > 0:
        poses["keyframe"] = _keyframe_pose(rig, 0.37 * rig.duration)
    b = _effectors(rig)
    for pose_name, A in poses.items():
        key = f"{name}/{pose_name}"
        posed = reference.copy_skeleton_at(skeleton, A)
        out[f"{key}/pose"] = A
        T = reference.forward_kinematics(posed)
        out[f"{key}/forward_kinematics"] = T
        out[f"{key}/transformed_tips"] = reference.transformed_tips(posed, np.arange(m))
        out[f"{key}/kinematics_jacobian"] = reference.kinematics_jacobian(posed, b)
        if rig.W is not None:
            keep = slice(None, None, vertex_stride)
            out[f"{key}/linear_blend_skinning"] = reference.linear_blend_skinning(
                rig.V[keep], skeleton, T, rig.W[keep])

    # IK from rest towards the random pose's effectors (reachable) and
    # towards points pushed far outward (unreachable).
    reachable = reference.transformed_tips(reference.copy_skeleton_at(skeleton, poses["random"]), b)
    unreachable = reachable + 10 * np.tile(rng.normal(size=3), b.size)
    for target_name, target in (("reachable", reachable), ("unreachable", unreachable)):
        key = f"{name}/ik-{target_name}"
        f, grad_f, proj_z = reference.end_effectors_objective_and_gradient(skeleton, b, target)
        z0 = np.zeros(3 * m)
        out[f"{key}/target"] = target
        out[f"{key}/objective"] = np.array([f(z0), f(poses["random"])])
        out[f"{key}/gradient"] = grad_f(z0)
        out[f"{key}/projection"] = proj_z(rng.uniform(-400, 400, size=3 * m))
        out[f"{key}/line_search"] = np.array([reference.line_search(f, proj_z, z0, -grad_f(z0), 10000)])
        z = reference.projected_gradient_descent(f, grad_f, proj_z, PGD_ITERATIONS, z0)
        out[f"{key}/projected_gradient_descent"] = z
        out[f"{key}/projected_gradient_descent_energy"] = np.array([f(z)])

    for bone, keys in enumerate(rig.fk_anim):
        if keys:
            times = np.concatenate([[keys[0][0] - 0.5, keys[-1][0] + 0.5],
                                    [t for t, _ in keys],
                                    np.linspace(keys[0][0], keys[-1][0], 11)])
            out[f"{name}/bone{bone}/catmull_rom_interpolation"] = np.array(
                [reference.catmull_rom_interpolation(keys, t) for t in times])
            out[f"{name}/bone{bone}/catmull_rom_times"] = times
    return out


def euler_cases() -> dict[str, np.ndarray]:
    return {"euler/angles": EULER_CASES,
            "euler/euler_angles_to_transform": np.array(
                [reference.euler_angles_to_transform(a) for a in EULER_CASES])}


def project_rigs() -> dict[str, "kinlib.Rig"]:
    return {name: kinlib.bundled_rig(name) for name in kinlib.BUNDLED_RIGS}


def course_rigs(course_data: Path) -> dict[str, "kinlib.Rig"]:
    return {name: kinlib.read_rig(course_data / f"{name}.json", weights="optional")
            for name in COURSE_RIGS}


def compute_all(course_data: Path | None) -> dict[str, np.ndarray]:
    """Every golden output; course rigs only when ``course_data`` is given."""
    out = euler_cases()
    for name, rig in project_rigs().items():
        out.update(rig_cases(f"data/{name}", rig))
    if course_data is not None:
        for name, rig in course_rigs(course_data).items():
            out.update(rig_cases(f"course/{name}", rig, COURSE_VERTEX_STRIDE))
    return out


def save(path: Path, arrays: dict[str, np.ndarray]):
    """Write ``arrays`` as an ``.npz`` that ``np.load`` reads; unlike
    ``np.savez_compressed`` the bytes depend on the values only (no
    timestamps, sorted keys), so an unchanged reference leaves git clean."""
    import zipfile

    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for key in sorted(arrays):
            info = zipfile.ZipInfo(key + ".npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            with archive.open(info, "w") as file:
                np.lib.format.write_array(file, np.ascontiguousarray(arrays[key]),
                                          allow_pickle=False)


def load(path: Path = GOLDEN_FILE) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as data:
        return {key: data[key] for key in data.files}


def tolerance(key: str) -> float:
    quantity = key.rsplit("/", 1)[1]
    return TOLERANCES.get(quantity, 0.0)


def compare(expected: dict, got: dict) -> list[str]:
    """Readable differences between two sets of outputs (empty if equal)."""
    problems = []
    for key in sorted(set(expected) | set(got)):
        if key not in got:
            problems.append(f"{key}: missing from the recomputed outputs")
        elif key not in expected:
            problems.append(f"{key}: not in the golden file (run `make golden`)")
        elif expected[key].shape != got[key].shape:
            problems.append(f"{key}: shape {got[key].shape}, golden {expected[key].shape}")
        else:
            error = float(np.max(np.abs(expected[key] - got[key]), initial=0.0))
            if not error <= tolerance(key):
                problems.append(f"{key}: max |difference| {error:.3g} > {tolerance(key):g}")
    return problems
