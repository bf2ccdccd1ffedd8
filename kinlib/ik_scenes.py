"""The workbook's IK scenes and their exact optima (data/ik-optima.json).

The optima were computed by the TAs' exact constrained solver; here you
only read them, to see how close your own solver gets.
"""
from __future__ import annotations

import json
import time

import numpy as np

from .bundled_rigs import DATA_DIR, bundled_rig
from .workbook import AUTOGRADING_MESSAGE, autograding, try_call

SCENES_FILE = DATA_DIR / "ik-optima.json"


def ik_scenes() -> list[dict]:
    """Each scene: name, rig, effectors, targets (k,3), start, optimum_energy, optimum_angles."""
    return json.loads(SCENES_FILE.read_text())


def ik_scene_report(iterations: int = 100, rigs=None) -> list[dict]:
    """Run your projected gradient descent on the scenes and compare its energy
    with the exact optimum, one line per scene as it finishes.

    Parameters
    ----------
    iterations : int
        Iterations of projected gradient descent per scene, from the scene's start.
    rigs : list of str, optional
        Only the scenes of these rigs (e.g. ``["desk-lamp"]``); all by default.

    Returns
    -------
    list of dict
        One row per scene: ``scene``, ``energy``, ``optimum``, ``seconds``, or
        ``scene`` and ``message`` when your functions could not run; none
        while nbgrader autogrades (``kinlib.workbook.autograding``).
    """
    if autograding():
        print(f"ik_scene_report: {AUTOGRADING_MESSAGE}")
        return []
    scenes = [s for s in ik_scenes() if rigs is None or s["rig"] in rigs]
    width = max([len("scene")] + [len(s["name"]) for s in scenes])
    print(f"{'scene':{width}s}  {'your energy':>12s}  {'exact optimum':>13s}  {'seconds':>7s}"
          f"   ({iterations} iterations from each scene's start)")
    rows = []
    for scene in scenes:
        start = time.perf_counter()
        rig = bundled_rig(scene["rig"])
        b, targets = np.array(scene["effectors"]), np.array(scene["targets"]).reshape(-1)
        functions, message = try_call("end_effectors_objective_and_gradient", rig.skeleton, b, targets)
        if message is None:
            f, grad_f, proj_z = functions
            z, message = try_call("projected_gradient_descent", f, grad_f, proj_z, iterations,
                                  np.array(scene["start"], dtype=float))
        if message is not None:
            print(f"{scene['name']:{width}s}  {message}", flush=True)
            rows.append({"scene": scene["name"], "message": message})
            continue
        energy, seconds = f(z), time.perf_counter() - start
        print(f"{scene['name']:{width}s}  {energy:12.6g}  {scene['optimum_energy']:13.6g}  {seconds:7.1f}",
              flush=True)
        rows.append({"scene": scene["name"], "energy": energy, "optimum": scene["optimum_energy"],
                     "seconds": seconds})
    return rows
