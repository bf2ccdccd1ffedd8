"""Analytic, forward- and reverse-mode Jacobians agree; the better IK solvers behave
as the theory says, and none beats the exact optimum."""
import numpy as np
import pytest

import kinlib
from autograder import reference as R
from autograder.jacobians import analytic_jacobian, forward_mode_jacobian, reverse_mode_jacobian
from autograder.solvers import (IKProblem, gauss_newton, gradient_descent, ipopt,
                                levenberg_marquardt)
from kinlib.random_skeleton import random_pose, random_skeleton


def _skeletons(course_rigs):
    rng = np.random.default_rng(5)
    for name in kinlib.BUNDLED_RIGS:
        rig = kinlib.bundled_rig(name)
        b = rig.ik_constraints if rig.ik_constraints.size else np.array([len(rig.skeleton) - 1])
        yield name, R.copy_skeleton_at(rig.skeleton, random_pose(rng, rig.skeleton)), b
    for name, rig in course_rigs.items():
        b = rig.ik_constraints if rig.ik_constraints.size else np.array([len(rig.skeleton) - 1])
        yield f"course-{name}", R.copy_skeleton_at(rig.skeleton, random_pose(rng, rig.skeleton)), b
    for k in range(4):
        skeleton = random_skeleton(rng, int(rng.integers(3, 15)), shuffle=True)
        b = rng.choice(len(skeleton), size=min(3, len(skeleton)), replace=False)
        yield f"random-{k}", R.copy_skeleton_at(skeleton, random_pose(rng, skeleton)), b


@pytest.fixture(scope="module")
def course_rigs(course_data):
    return {name: kinlib.read_rig(course_data / f"{name}.json", weights="optional")
            for name in ("robot-arm", "ikea-lamp", "chimpanzee-hand")}


def test_analytic_forward_and_reverse_jacobians_agree_and_match_finite_differences(course_rigs):
    for name, skeleton, b in _skeletons(course_rigs):
        exact = analytic_jacobian(skeleton, b)
        scale = max(1.0, float(np.max(np.abs(R.transformed_tips(skeleton, b)))))
        assert np.max(np.abs(forward_mode_jacobian(skeleton, b) - exact)) < 1e-9 * scale, name
        assert np.max(np.abs(reverse_mode_jacobian(skeleton, b) - exact)) < 1e-9 * scale, name
        # forward differences: rounding eps·s/h ≈ 2e-9·s plus truncation ≈ 1.5e-11·s
        assert np.max(np.abs(R.kinematics_jacobian(skeleton, b) - exact)) < 1e-6 * scale, name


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
    assert gn.energies[-1] == gn.energies[-10]  # ... and no longer moving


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


def test_levenberg_marquardt_reaches_the_optimum_of_the_reachable_lamp():
    problem, start = _scene("desk-lamp-reachable")
    assert levenberg_marquardt(problem, 30, start).energy < 1e-8
