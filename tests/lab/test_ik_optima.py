"""The exact IK optima in data/ are current, feasible, and no solver beats them."""
import json

import numpy as np

from autograder import reference
from autograder.lab import ik_optima
from autograder.lab.exact_ik import solve_exact_ik
from kinlib import bundled_rig, ik_scenes


def test_committed_optima_match_a_fresh_solve():
    assert ik_optima.main(["check"]) == 0


def test_optimum_angles_are_within_limits_and_give_the_optimum_energy():
    for scene in ik_scenes():
        rig = bundled_rig(scene["rig"])
        angles = np.array(scene["optimum_angles"])
        lower = np.concatenate([b.xzx_min for b in rig.skeleton])
        upper = np.concatenate([b.xzx_max for b in rig.skeleton])
        assert np.all(angles >= lower) and np.all(angles <= upper), scene["name"]
        f, _, _ = reference.end_effectors_objective_and_gradient(rig.skeleton, scene["effectors"],
                                                         np.array(scene["targets"]).reshape(-1))
        # angles are rounded to 1e-6 degrees in the file: E moves by ~|J| 1e-6
        assert abs(f(angles) - scene["optimum_energy"]) < 1e-6, scene["name"]


def test_projected_gradient_descent_never_beats_the_exact_optimum():
    for scene in ik_scenes():
        rig = bundled_rig(scene["rig"])
        f, grad_f, proj_z = reference.end_effectors_objective_and_gradient(
            rig.skeleton, scene["effectors"], np.array(scene["targets"]).reshape(-1))
        z = reference.projected_gradient_descent(f, grad_f, proj_z, 50, np.array(scene["start"]))
        assert f(z) >= scene["optimum_energy"] - 1e-9, scene["name"]


def test_exact_ik_reports_success_on_an_unreachable_target_so_residual_and_kkt_decide():
    rig = bundled_rig("desk-lamp")
    far = reference.transformed_tips(rig.skeleton, rig.ik_constraints) + 10.0
    result = solve_exact_ik(rig.skeleton, rig.ik_constraints, far)
    assert result.energy > 1.0          # far from zero: the target is out of reach
    assert result.kkt < 1e-6            # yet optimal within the limits
    scene_names = [s["name"] for s in json.loads(ik_optima.SCENES_FILE.read_text())]
    assert "desk-lamp-unreachable" in scene_names
