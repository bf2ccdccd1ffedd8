"""Analytic, forward- and reverse-mode Jacobians agree; the better IK solvers behave
as the theory says, and none beats the exact optimum."""
import numpy as np
import pytest

import kinlib
from autograder import reference
from autograder.lab.jacobians import analytic_jacobian, forward_mode_jacobian, reverse_mode_jacobian
from autograder.lab.exact_ik import ipopt
from autograder.lab.race import compare_solvers
from autograder.lab.solvers import (IKProblem, _step, bounded_step, free_angles, gauss_newton,
                                    gradient_descent, iterations_to, levenberg_marquardt,
                                    projected_gradient_norm)
from kinlib.random_skeleton import random_pose, random_skeleton

STARTS = 16   # random starts of IPOPT and Levenberg-Marquardt where the tests want the optimum


def _skeletons(course_rigs):
    rng = np.random.default_rng(5)
    for name in kinlib.BUNDLED_RIGS:
        rig = kinlib.bundled_rig(name)
        b = rig.ik_constraints if rig.ik_constraints.size else np.array([len(rig.skeleton) - 1])
        yield name, reference.copy_skeleton_at(rig.skeleton, random_pose(rng, rig.skeleton)), b
    for name, rig in course_rigs.items():
        b = rig.ik_constraints if rig.ik_constraints.size else np.array([len(rig.skeleton) - 1])
        yield f"course-{name}", reference.copy_skeleton_at(rig.skeleton, random_pose(rng, rig.skeleton)), b
    for k in range(4):
        skeleton = random_skeleton(rng, int(rng.integers(3, 15)), shuffle=True)
        b = rng.choice(len(skeleton), size=min(3, len(skeleton)), replace=False)
        yield f"random-{k}", reference.copy_skeleton_at(skeleton, random_pose(rng, skeleton)), b


@pytest.fixture(scope="module")
def course_rigs(course_data):
    return {name: kinlib.read_rig(course_data / f"{name}.json", weights="optional")
            for name in ("robot-arm", "ikea-lamp", "chimpanzee-hand")}


def test_analytic_forward_and_reverse_jacobians_agree_and_match_finite_differences(course_rigs):
    for name, skeleton, b in _skeletons(course_rigs):
        exact = analytic_jacobian(skeleton, b)
        scale = max(1.0, float(np.max(np.abs(reference.transformed_tips(skeleton, b)))))
        assert np.max(np.abs(forward_mode_jacobian(skeleton, b) - exact)) < 1e-9 * scale, name
        assert np.max(np.abs(reverse_mode_jacobian(skeleton, b) - exact)) < 1e-9 * scale, name
        # forward differences: rounding eps·s/h ≈ 2e-9·s plus truncation ≈ 1.5e-11·s
        assert np.max(np.abs(reference.kinematics_jacobian(skeleton, b) - exact)) < 1e-6 * scale, name


def _scene(name):
    scene = next(s for s in kinlib.ik_scenes() if s["name"] == name)
    rig = kinlib.bundled_rig(scene["rig"])
    return IKProblem(rig.skeleton, scene["effectors"], scene["targets"]), np.array(scene["start"])


def test_gauss_newton_stalls_out_of_reach_where_levenberg_marquardt_converges():
    problem, start = _scene("desk-lamp-unreachable")
    exact = ipopt(problem, start).energy
    gn = gauss_newton(problem, 60, start)
    lm = levenberg_marquardt(problem, 60, start)
    assert abs(lm.energy - exact) < 1e-8
    assert gn.energy > exact + 1e-3           # stuck well above the optimum
    # ... and stopped before its 60 iterations because no step along its direction
    # lowers E, at a point that is no minimum (the projected gradient is far from 0)
    assert len(gn.energies) - 1 < 60
    assert projected_gradient_norm(problem, gn.angles, problem.gradient(gn.angles)) > 1e-4


@pytest.mark.parametrize("name", ["desk-lamp-reachable", "desk-lamp-unreachable",
                                  "hand-reachable", "hand-unreachable"])
def test_no_solver_beats_ipopt_and_all_stay_within_the_limits(name):
    problem, start = _scene(name)
    exact = ipopt(problem, start, starts=4)
    for run in (gradient_descent(problem, 40, start), gauss_newton(problem, 40, start),
                levenberg_marquardt(problem, 40, start), exact):
        assert np.array_equal(problem.project(run.angles), run.angles), run.solver
        assert exact.energy <= run.energy + 1e-9, run.solver
        assert all(b <= a + 1e-15 for a, b in zip(run.energies, run.energies[1:])), run.solver


@pytest.mark.parametrize("name", ["desk-lamp-reachable", "hand-reachable"])
def test_levenberg_marquardt_reaches_the_precomputed_optimum_of_the_reachable_scenes(name):
    problem, start = _scene(name)
    optimum = next(s for s in kinlib.ik_scenes() if s["name"] == name)["optimum_energy"]
    assert abs(levenberg_marquardt(problem, 200, start, starts=STARTS).energy - optimum) < 1e-8


def _reachable_problems(course_rigs, seeds=range(3)):
    """Every bundled and course rig, targets at the tips of seeded random poses within the limits."""
    rigs = {name: kinlib.bundled_rig(name) for name in kinlib.BUNDLED_RIGS}
    rigs.update({f"course-{name}": rig for name, rig in course_rigs.items()})
    for name, rig in rigs.items():
        b = rig.ik_constraints if rig.ik_constraints.size else np.array([len(rig.skeleton) - 1])
        for seed in seeds:
            pose = random_pose(np.random.default_rng(seed), rig.skeleton)
            targets = reference.transformed_tips(reference.copy_skeleton_at(rig.skeleton, pose), b)
            yield f"{name} seed {seed}", rig, b, targets


def test_levenberg_marquardt_matches_ipopt_on_reachable_targets_of_every_rig(course_rigs):
    # From rest alone LM stops at a constrained local minimum on some of these
    # (hand seed 1, course IKEA lamp seed 2): both get the same random starts.
    for name, rig, b, targets in _reachable_problems(course_rigs):
        problem = IKProblem(rig.skeleton, b, targets)
        start = np.zeros(3 * len(rig.skeleton))
        exact = ipopt(problem, start, starts=STARTS)
        lm = levenberg_marquardt(problem, 200, start, starts=STARTS)
        assert exact.energy <= lm.energy + 1e-9, name
        assert abs(lm.energy - exact.energy) < 1e-8, name
        assert np.array_equal(problem.project(lm.angles), lm.angles), name


def test_levenberg_marquardt_from_rest_alone_can_stop_at_a_constrained_local_minimum():
    # why the multi-start: a KKT point of the limits that is not the optimum
    rig = kinlib.bundled_rig("hand")
    pose = random_pose(np.random.default_rng(1), rig.skeleton)
    problem = IKProblem(rig.skeleton, rig.ik_constraints,
                        reference.transformed_tips(reference.copy_skeleton_at(rig.skeleton, pose), rig.ik_constraints))
    lm = levenberg_marquardt(problem, 200, np.zeros(3 * len(rig.skeleton)))
    assert lm.energy > 1e-6
    assert projected_gradient_norm(problem, lm.angles, problem.gradient(lm.angles)) < 1e-12
    assert len(lm.energies) < 201                 # stopped by the KKT rule, not the iteration cap


def test_bounded_step_stays_within_the_limits_and_lets_the_other_angles_make_up():
    rig = kinlib.bundled_rig("desk-lamp")
    problem = IKProblem(rig.skeleton, rig.ik_constraints,
                        reference.transformed_tips(rig.skeleton, rig.ik_constraints) + [0.3, -0.2, 0.1])
    z = problem.project(np.array(problem.upper, dtype=float).clip(-50, 50))
    J, r = problem.jacobian(z), problem.residual(z)
    free = free_angles(problem, z, 2 * J.T @ r)
    dz = bounded_step(problem, z, J, r, free)
    assert np.all(z + dz >= problem.lower) and np.all(z + dz <= problem.upper)
    projected = problem.project(z + _step(J, r, free)) - z
    # the linearised residual after the bounded step is no worse than after the cut one
    assert np.linalg.norm(J @ dz + r) <= np.linalg.norm(J @ projected + r) + 1e-12


def test_compare_solvers_on_every_bundled_and_course_rig(course_rigs, monkeypatch):
    import matplotlib
    matplotlib.use("Agg")
    for name, rig, b, targets in _reachable_problems(course_rigs, seeds=[0]):
        runs = compare_solvers(rig, targets, iterations=30, plot=name == "hand seed 0",
                               effectors=b, starts=STARTS)
        assert [run.solver.split(" (")[0] for run in runs] == [
            "projected gradient descent", "Gauss-Newton", "Levenberg-Marquardt", "IPOPT"], name
        problem = IKProblem(rig.skeleton, b, targets)
        exact = runs[-1]
        for run in runs:
            assert np.array_equal(problem.project(run.angles), run.angles), (name, run.solver)
            assert exact.energy <= run.energy + 1e-9, (name, run.solver)
            assert len(run.energies) == len(run.seconds), (name, run.solver)
        assert abs(runs[2].energy - exact.energy) < 1e-8, name
        assert iterations_to(exact) is not None and iterations_to(runs[2]) is not None, name
