"""The compiled IK solve (autograder.lab.native) takes the Python solvers' steps.

autograder/lab/solvers.py is the readable version; ik_solve.c runs the same
algorithm in one call. Here every bundled and course rig (and shuffled
random skeletons) is solved both ways from rest towards reachable targets,
and the angles after every iteration must agree to 1e-10 (relative to the
largest angle, at least 1 degree).

Runs that stop at a limit-pinned KKT point with E > 0 are left out of the
iterate-by-iterate comparison: there the Gauss-Newton / Levenberg-Marquardt
map amplifies rounding (any two FK codes, e.g. CasADi's and numpy's, drift
apart by a factor ~2 per iteration there). The runs compared are those the
Python solver brings to E < 1e-10, which is the use the compiled solve is for.
"""
import os
import subprocess
import sys

import numpy as np
import pytest

import kinlib
from autograder import reference
from autograder.lab import native, race, solvers
from autograder.lab.compiled_ik import CompiledIKProblem
from autograder.lab.native import NativeIK, library
from conftest import REPO
from kinlib.random_skeleton import random_pose, random_skeleton

SOLVED = 1e-10
SAME = 1e-10            # largest difference of any angle at any iteration, relative to max(1, |z|)
# Relative because Gauss-Newton's least-norm steps on the hand (15 rows, 60 angles) amplify
# rounding by the condition of J: numpy's FK and CasADi's (CompiledIKProblem) already differ by
# up to 3e-10 degrees there on angles near 80 degrees (4e-12 relative); ours by as much.


class RecordsIterates:
    """For an IK problem class: remember the angles of every Jacobian, the solvers' iterates."""

    def __post_init__(self):
        super().__post_init__()
        self.iterates = []

    def jacobian(self, A):
        self.iterates.append(np.array(A, dtype=float))
        return super().jacobian(A)


class RecordingProblem(RecordsIterates, solvers.IKProblem):
    """An IKProblem that remembers the angles of every Jacobian: the solvers' iterates."""


def python_iterates(method, skeleton, b, targets, iterations, z0):
    problem = RecordingProblem(skeleton, b, targets)
    solver = solvers.gauss_newton if method == "GN" else solvers.levenberg_marquardt
    run = solver(problem, iterations, z0)
    path = problem.iterates[:len(run.energies)]
    if len(path) < len(run.energies):          # stopped by the iteration count: the end not evaluated
        path.append(run.angles)
    return run, np.array(path)


def effectors(rig):
    if rig.ik_constraints.size:
        return rig.ik_constraints
    below = kinlib.children(rig.skeleton)
    return np.array([j for j in range(len(rig.skeleton)) if not below[j]])


def reachable(skeleton, b, seed):
    pose = random_pose(np.random.default_rng(seed), skeleton)
    return reference.transformed_tips(reference.copy_skeleton_at(skeleton, pose), b)


def assert_same_iterates(method, skeleton, b, targets, iterations=60, label=""):
    """True if the Python run reached E < SOLVED (and then the iterates were compared)."""
    z0 = np.zeros(3 * len(skeleton))
    run, path = python_iterates(method, skeleton, b, targets, iterations, z0)
    if run.energy >= SOLVED:
        return False
    compiled = native.solve(skeleton, b, targets, z0, method=method, iterations=iterations,
                            record_iterates=True)
    assert compiled.native
    common = min(len(path), len(compiled.iterates))
    # the two may differ by one last iteration at rounding level (E ~ 1e-30 either way)
    assert abs(len(path) - len(compiled.iterates)) <= 1, label
    scale = max(1.0, np.abs(path).max())
    assert np.abs(compiled.iterates[:common] - path[:common]).max() <= SAME * scale, label
    assert np.abs(compiled.angles - run.angles).max() <= SAME * scale, label
    assert compiled.energy < SOLVED, label
    energies = np.array(run.energies[:common])
    assert np.all(np.abs(np.array(compiled.energies[:common]) - energies) <= 1e-9 * energies + 1e-20), label
    return True


@pytest.fixture(scope="module")
def compiled_library():
    if library.load() is None:
        from conftest import require
        require(False, f"no compiled IK solver: {library.why_not()}")
    return library.load()


@pytest.mark.parametrize("method", ["GN", "LM"])
@pytest.mark.parametrize("name", kinlib.BUNDLED_RIGS)
def test_compiled_solve_takes_the_python_solvers_iterates_on_the_bundled_rigs(compiled_library, name,
                                                                              method):
    rig = kinlib.bundled_rig(name)
    b = effectors(rig)
    compared = sum(assert_same_iterates(method, rig.skeleton, b, reachable(rig.skeleton, b, seed),
                                        label=f"{name} seed {seed}") for seed in range(6))
    assert compared >= 2, f"{name}: only {compared} of 6 runs reached E < 1e-10 in Python"


@pytest.mark.course_data
@pytest.mark.parametrize("method", ["GN", "LM"])
@pytest.mark.parametrize("name", ["robot-arm", "ikea-lamp", "chimpanzee-hand"])
def test_compiled_solve_takes_the_python_solvers_iterates_on_the_course_rigs(compiled_library, course_data,
                                                                             name, method):
    rig = kinlib.read_rig(course_data / f"{name}.json", weights="optional")
    b = effectors(rig)
    compared = sum(assert_same_iterates(method, rig.skeleton, b, reachable(rig.skeleton, b, seed),
                                        label=f"course {name} seed {seed}") for seed in range(6))
    assert compared >= 1, f"course {name}: no run reached E < 1e-10 in Python"


class RecordingCompiledProblem(RecordsIterates, CompiledIKProblem):
    """CompiledIKProblem (CasADi's FK) that remembers its iterates like RecordingProblem."""


def well_conditioned(method, skeleton, b, targets, path, iterations=60):
    """True when CasADi's FK (CompiledIKProblem) takes numpy's iterates to SAME: rounding is not amplified."""
    problem = RecordingCompiledProblem(skeleton, b, targets)
    (solvers.gauss_newton if method == "GN" else solvers.levenberg_marquardt)(
        problem, iterations, np.zeros(3 * len(skeleton)))
    casadi = np.array(problem.iterates)
    common = min(len(casadi), len(path))
    return np.abs(casadi[:common] - path[:common]).max() <= SAME * max(1.0, np.abs(path).max())


def test_compiled_solve_takes_the_python_solvers_iterates_on_shuffled_random_skeletons(compiled_library):
    # Random skeletons have unlimited angles, and from rest some runs wander to 1000 degrees
    # and more, where two correct FKs (numpy's, CasADi's) already drift apart by 1e-6: those
    # are left out (well_conditioned), the others compared.
    compared = 0
    for seed in range(10):
        rng = np.random.default_rng(100 + seed)
        skeleton = random_skeleton(rng, int(rng.integers(2, 14)))      # parents may follow children
        b = rng.choice(len(skeleton), size=int(rng.integers(1, min(3, len(skeleton)) + 1)), replace=False)
        targets = reachable(skeleton, b, seed)
        for method in ("GN", "LM"):
            run, path = python_iterates(method, skeleton, b, targets, 60, np.zeros(3 * len(skeleton)))
            if well_conditioned(method, skeleton, b, targets, path):
                compared += assert_same_iterates(method, skeleton, b, targets, label=f"random {seed} {method}")
    assert compared >= 12, f"only {compared} of 20 random runs compared"


def test_compiled_multi_start_keeps_the_python_multi_starts_best(compiled_library):
    # hand seed 1: from rest LM stops at a limit-pinned KKT point (tests/lab/test_jacobians_and_solvers.py)
    rig = kinlib.bundled_rig("hand")
    b = rig.ik_constraints
    targets = reachable(rig.skeleton, b, 1)
    z0 = np.zeros(3 * len(rig.skeleton))
    python = solvers.levenberg_marquardt(solvers.IKProblem(rig.skeleton, b, targets), 200, z0, starts=8)
    compiled = native.solve(rig.skeleton, b, targets, z0, iterations=200, starts=8)
    assert compiled.starts_run > 1 and compiled.best_start > 0
    assert python.energy < 1e-20 and compiled.energy < 1e-20
    # (the stuck starts end at their KKT points after iteration counts that rounding decides)
    assert np.abs(compiled.angles - python.angles).max() <= SAME * max(1.0, np.abs(python.angles).max())
    problem = solvers.IKProblem(rig.skeleton, b, targets)
    assert problem.energy(compiled.angles) == pytest.approx(compiled.energy, abs=1e-20)


def test_python_multi_start_returns_the_angles_of_its_best_energy():
    rig = kinlib.bundled_rig("hand")
    problem = solvers.IKProblem(rig.skeleton, rig.ik_constraints, reachable(rig.skeleton, rig.ik_constraints, 1))
    run = solvers.levenberg_marquardt(problem, 200, np.zeros(3 * len(rig.skeleton)), starts=8)
    assert problem.energy(run.angles) == pytest.approx(run.energy, abs=1e-20)


def test_compiled_solve_is_bit_for_bit_the_same_run_to_run(compiled_library):
    rig = kinlib.bundled_rig("tentacle")
    b = effectors(rig)
    targets = reachable(rig.skeleton, b, 3)
    runs = [native.solve(rig.skeleton, b, targets, method="LM", starts=3) for _ in range(3)]
    for run in runs[1:]:
        assert np.array_equal(run.angles, runs[0].angles)
        assert run.energies == runs[0].energies


def test_compiled_solve_stays_within_the_limits(compiled_library):
    rig = kinlib.bundled_rig("hand")
    solver = NativeIK(rig.skeleton, rig.ik_constraints)
    far = np.tile([0.0, 0.0, 10.0], rig.ik_constraints.size)      # out of reach: ends on limits
    for method in ("GN", "LM"):
        run = solver.solve(far, method=method, iterations=30, record_iterates=True)
        assert np.all(run.iterates >= solver.lower) and np.all(run.iterates <= solver.upper)


def test_solve_names_a_wrong_argument():
    rig = kinlib.bundled_rig("robot-arm")
    solver = NativeIK(rig.skeleton, effectors(rig))
    with pytest.raises(ValueError, match="targets"):
        solver.solve(np.zeros(4))
    with pytest.raises(ValueError, match="targets"):
        solver.solve([np.nan, 0, 0])
    with pytest.raises(ValueError, match="z0"):
        solver.solve(np.zeros(3), np.zeros(5))
    with pytest.raises(ValueError, match="method"):
        solver.solve(np.zeros(3), method="BFGS")
    with pytest.raises(ValueError, match="starts"):
        solver.solve(np.zeros(3), starts=0)
    with pytest.raises(ValueError, match="effectors"):
        NativeIK(rig.skeleton, [len(rig.skeleton)])
    with pytest.raises(ValueError, match="effectors"):
        NativeIK(rig.skeleton, [])


def test_without_a_compiler_the_python_solvers_run_instead(tmp_path):
    # a fresh process: CC names no compiler and the cache is empty, so nothing can be built
    code = ("import numpy as np, kinlib\n"
            "from autograder.lab import native\n"
            "from autograder.lab.native import library\n"
            "rig = kinlib.bundled_rig('robot-arm')\n"
            "run = native.solve(rig.skeleton, [len(rig.skeleton) - 1], [0.3, 0.2, 0.5], iterations=50)\n"
            "print(native.available(), run.native, run.solver, '|', library.why_not())\n"
            "print(repr(run.energy))\n")
    env = dict(os.environ, CC="no-such-compiler-here", KINLIB_NATIVE_CACHE=str(tmp_path))
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True, text=True,
                         check=True).stdout.splitlines()
    assert out[0].startswith("False False Levenberg-Marquardt (Python fallback) | no C compiler")
    rig = kinlib.bundled_rig("robot-arm")
    python = solvers.levenberg_marquardt(solvers.IKProblem(rig.skeleton, [len(rig.skeleton) - 1], [0.3, 0.2, 0.5]),
                                         50, np.zeros(3 * len(rig.skeleton)))
    assert float(out[1]) == python.energy


def test_the_library_is_built_once_and_cached_by_source_and_compiler(compiled_library, tmp_path):
    code = ("from autograder.lab.native import library\n"
            "assert library.load() is not None, library.why_not()\n"
            "print(sorted(p.name for p in library.cache_folder().iterdir()))\n")
    env = dict(os.environ, KINLIB_NATIVE_CACHE=str(tmp_path))
    first = subprocess.run([sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True, text=True,
                           check=True).stdout
    built = next(tmp_path.glob("ik_solve-*.so"))
    stamp = built.stat().st_mtime_ns
    second = subprocess.run([sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True, text=True,
                            check=True).stdout
    assert first == second and first.count(".so") == 1       # no temporary files left behind
    assert built.stat().st_mtime_ns == stamp                 # reused, not rebuilt


def test_the_stall_rule_gives_up_the_same_starts_compiled_and_in_the_python_fallback(compiled_library):
    rig = kinlib.bundled_rig("hand")
    b = rig.ik_constraints
    compiled, fallback = NativeIK(rig.skeleton, b), NativeIK(rig.skeleton, b)
    fallback._library = None                      # as without a compiler
    for seed in (1, 4, 7):
        targets = reachable(rig.skeleton, b, seed)
        fast = compiled.solve(targets, iterations=100, **native.MULTI_START)
        slow = fallback.solve(targets, iterations=100, **native.MULTI_START)
        assert fast.native and not slow.native
        assert (fast.starts_run, fast.best_start) == (slow.starts_run, slow.best_start), seed
        assert fast.energy < 1e-20 and slow.energy < 1e-20, seed
        assert np.abs(fast.angles - slow.angles).max() <= SAME * max(1.0, np.abs(slow.angles).max()), seed


def test_the_multi_start_policy_solves_every_reachable_target_of_the_hand(compiled_library):
    # the policy the benchmarks measure (bench_peers.py): 100 % there on 100 targets; here 20
    rig = kinlib.bundled_rig("hand")
    b = rig.ik_constraints
    solver = NativeIK(rig.skeleton, b)
    problem = solvers.IKProblem(rig.skeleton, b, np.zeros(3 * b.size))
    rng = np.random.default_rng(11)
    for _ in range(20):
        problem.targets = reference.transformed_tips(reference.copy_skeleton_at(rig.skeleton, random_pose(rng, rig.skeleton)), b)
        run = solver.solve(problem.targets, iterations=100, converged=1e-10, enough=1e-10, **native.MULTI_START)
        assert problem.energy(run.angles) < 1e-10


def test_compare_solvers_races_the_compiled_gauss_newton_and_levenberg_marquardt(compiled_library):
    import matplotlib
    matplotlib.use("Agg")
    rig = kinlib.bundled_rig("desk-lamp")
    b = rig.ik_constraints
    targets = reachable(rig.skeleton, b, 0)
    runs = race.compare_solvers(rig, targets, iterations=30, plot=False, starts=4)
    assert [run.solver for run in runs[1:3]] == ["Gauss-Newton (compiled)", "Levenberg-Marquardt (compiled)"]
    problem = solvers.IKProblem(rig.skeleton, b, targets)
    z0 = np.zeros(3 * len(rig.skeleton))
    for run, python in ((runs[1], solvers.gauss_newton(problem, 30, z0)),
                        (runs[2], solvers.levenberg_marquardt(problem, 30, z0, starts=4))):
        assert np.abs(run.angles - python.angles).max() <= SAME * max(1.0, np.abs(python.angles).max())
        assert len(run.energies) == len(run.seconds) == len(python.energies)


def test_the_drop_ins_take_an_ik_problem_like_the_python_solvers(compiled_library):
    scene = next(s for s in kinlib.ik_scenes() if s["name"] == "hand-reachable")
    rig = kinlib.bundled_rig("hand")
    moved = np.array(scene["targets"], dtype=float).reshape(-1, 3)
    moved[2, 0] += 0.01                                      # a 1 cm drag from the solved pose
    problem = CompiledIKProblem(rig.skeleton, scene["effectors"], moved)
    shown = np.array(scene["optimum_angles"], dtype=float)
    for fast, slow in ((native.gauss_newton, solvers.gauss_newton),
                       (native.levenberg_marquardt, solvers.levenberg_marquardt)):
        compiled, python = fast(problem, 5, shown), slow(solvers.IKProblem(rig.skeleton, scene["effectors"], moved),
                                                         5, shown)
        assert compiled.native and len(compiled.energies) == len(python.energies)
        assert np.abs(compiled.angles - python.angles).max() <= SAME * max(1.0, np.abs(python.angles).max())
        assert compiled.energy < compiled.energies[0]
