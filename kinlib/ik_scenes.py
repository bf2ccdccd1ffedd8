"""The workbook's IK scenes and their exact optima (data/ik-optima.json).

The optima were computed by the TAs' exact constrained solver; here you
only read them, to see how close your own solver gets.
"""
from __future__ import annotations

import json

import numpy as np

from .bundled_rigs import DATA_DIR, bundled_rig
from .workbook import try_call

SCENES_FILE = DATA_DIR / "ik-optima.json"


def ik_scenes() -> list[dict]:
    """Each scene: name, rig, effectors, targets (k,3), start, optimum_energy, optimum_angles."""
    return json.loads(SCENES_FILE.read_text())


def ik_scene_report(iterations: int = 100) -> list[dict]:
    """Run your projected gradient descent on every scene and print how its
    energy compares with the exact optimum. Returns the rows."""
    rows = []
    print(f"{'scene':26s} {'your energy':>14s} {'exact optimum':>14s}  after {iterations} iterations")
    for scene in ik_scenes():
        rig = bundled_rig(scene["rig"])
        b, targets = np.array(scene["effectors"]), np.array(scene["targets"]).reshape(-1)
        functions, message = try_call("end_effectors_objective_and_gradient", rig.skeleton, b, targets)
        if message is None:
            f, grad_f, proj_z = functions
            z, message = try_call("projected_gradient_descent", f, grad_f, proj_z, iterations,
                                  np.array(scene["start"], dtype=float))
        if message is not None:
            print(f"{scene['name']:26s} {message}")
            rows.append({"scene": scene["name"], "message": message})
            continue
        energy = f(z)
        print(f"{scene['name']:26s} {energy:14.6g} {scene['optimum_energy']:14.6g}")
        rows.append({"scene": scene["name"], "energy": energy, "optimum": scene["optimum_energy"]})
    return rows
