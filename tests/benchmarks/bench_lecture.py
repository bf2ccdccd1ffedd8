"""Benchmark: drag-to-IK on the lecture page, kernel side (target >= 20 updates/s).

One update is what a mouse move over the IK tab costs the kernel: the chosen
target moves, three warm-started Levenberg-Marquardt iterations run
(``autograder.lab.lecture.ik_tab``'s default) and the view's buffers are
reassigned. The mouse goes round a 1 cm circle on the hand in 50 moves; the
largest effector-to-target distance seen is reported too. Measured in a real
IPython kernel (every widget change serialised and sent) and in this process
(the Python side alone). The page as a whole is bench_lecture_page.py's,
whose rows ``measure()`` adds.

Run: ``python tests/benchmarks/bench_lecture.py`` (about 2 minutes with the
browser rows); ``make bench`` imports ``measure()``.
Design notes: docs/internals.md, section tests/benchmarks/bench_lecture.py.
"""
from __future__ import annotations

import json
import sys
import textwrap
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(Path(__file__).resolve().parent))

TARGET_UPDATES_PER_S = 20.0
MOVES, WARM_UP = 50, 5
RADIUS = 0.01           # the circle's radius (the rigs are in metres)

DRAG = textwrap.dedent("""
    import json, time
    import numpy as np
    import kinlib
    from autograder.lab.lecture import ik_tab
    from kinlib.workbook import use
    import autograder.reference
    use(autograder.reference)

    def drag_around(tab, moves, radius):
        '''Move the mouse round a circle through target 0, facing the camera;
        seconds per move and the (largest) effector-to-target distance after each.'''
        targets = tab.targets
        picker = targets.press_picker                         # the mouse pressed on target 0
        with picker.hold_trait_notifications():
            picker.object = targets.handles[0]
            picker.point = tuple(targets.targets[0] - tab.view.centre + 1e-4)
        camera = np.asarray(tab.view.camera.quaternion, dtype=float)   # x, y, z, w
        x, y, z, w = camera
        rotation = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                             [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                             [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        right, up = rotation[:, 0], rotation[:, 1]          # the screen's axes in the world
        start = targets.targets[0] - tab.view.centre          # world coordinates
        seconds, distances = [], []
        for k in range(1, moves + 1):
            angle = 2 * np.pi * k / moves
            point = start + radius * ((np.cos(angle) - 1) * right + np.sin(angle) * up)
            begin = time.perf_counter()
            targets.picker.point = tuple(float(c) for c in point)   # what the browser sends
            seconds.append(time.perf_counter() - begin)
            gap = np.linalg.norm(tab.view.effectors - targets.targets, axis=1).max()
            distances.append(float(gap))
        return seconds, distances

    def bent_hand_tab():
        '''The IK tab on the hand, posed half-way between its joint limits and its
        targets on that pose's effectors: from there a small circle is within reach.'''
        rig = kinlib.bundled_rig("hand")
        try:        # every move solved and drawn before the next (the kernel's cost per update)
            tab = ik_tab(rig, background=False)
        except TypeError:                           # before the background worker
            tab = ik_tab(rig)
        low = np.concatenate([bone.xzx_min for bone in rig.skeleton])
        high = np.concatenate([bone.xzx_max for bone in rig.skeleton])
        middle = np.where(np.isfinite(low) & np.isfinite(high), (low + high) / 2, 0.0)
        posed = autograder.reference.copy_skeleton_at(rig.skeleton, middle)
        tips = autograder.reference.transformed_tips(posed, np.asarray(rig.ik_constraints))
        tab.angles = middle
        tab.targets.set_targets(tips.reshape(-1, 3))
        return tab

    def measure_drag(moves, warm_up, radius):
        tab = bent_hand_tab()
        drag_around(tab, warm_up, radius)
        seconds, distances = drag_around(tab, moves, radius)
        assert tab.view.message == "", tab.view.message
        return {"median_s": float(np.median(seconds)), "mean_s": float(np.mean(seconds)),
                "worst_distance": float(max(distances)), "solver": tab.solver.value,
                "iterations": tab.iterations.value}
    """)


def in_this_process(moves=MOVES, warm_up=WARM_UP) -> dict:
    """The drag measured here (widgets without a comm: nothing is sent)."""
    namespace = {}
    exec(DRAG, namespace)
    return namespace["measure_drag"](moves, warm_up, RADIUS)


def in_a_kernel(moves=MOVES, warm_up=WARM_UP) -> dict:
    """The drag measured inside a fresh IPython kernel (widget messages really sent)."""
    from jupyter_client.manager import start_new_kernel

    manager, client = start_new_kernel(kernel_name="python3", cwd=str(REPO))
    printed = []

    def keep(message):
        if message["msg_type"] == "stream" and message["content"]["name"] == "stdout":
            printed.append(message["content"]["text"])
        elif message["msg_type"] == "error":
            printed.append("ERROR " + "\n".join(message["content"]["traceback"]))

    try:
        code = DRAG + f"\nprint('RESULT', json.dumps(measure_drag({moves}, {warm_up}, {RADIUS})))\n"
        client.execute_interactive(code, timeout=300, output_hook=keep)
    finally:
        client.stop_channels()
        manager.shutdown_kernel(now=True)
    text = "".join(printed)
    lines = [line for line in text.splitlines() if line.startswith("RESULT ")]
    if not lines:
        raise RuntimeError(f"the kernel printed no result:\n{text}")
    return json.loads(lines[-1][len("RESULT "):])


def _rows(where: str, result: dict) -> list[dict]:
    per_s = 1.0 / result["median_s"]
    how = f"{result['solver']} x{result['iterations']}"
    case = f"hand: drag move (picker -> {how} -> view buffers), {where}"
    met = per_s >= TARGET_UPDATES_PER_S
    return [
        {"group": "view", "case": case, "value": per_s, "unit": "updates/s",
         "target": f">= {TARGET_UPDATES_PER_S:g} updates/s", "met": met,
         "note": f"median of {MOVES} moves"},
        {"group": "view", "case": case, "value": 1e3 * result["median_s"], "unit": "ms",
         "target": f"<= {1e3 / TARGET_UPDATES_PER_S:g} ms", "met": met},
        {"group": "view", "case": f"hand: largest effector-to-target distance while dragging, {where}",
         "value": result["worst_distance"], "unit": "m", "target": None, "met": None,
         "note": f"circle of radius {RADIUS * 100:g} cm in {MOVES} moves"},
    ]


def measure(quick: bool = False) -> list[dict]:
    """The rows: updates per second and ms per move, in a kernel and in-process.

    ``quick`` measures 10 moves instead of 50 and only in this process.
    """
    import bench_lecture_page

    moves = 10 if quick else MOVES
    rows = _rows("in-process", in_this_process(moves))
    if not quick:
        rows = _rows("in a kernel", in_a_kernel(moves)) + rows
    return rows + bench_lecture_page.measure(quick)


if __name__ == "__main__":
    try:
        from bench_rows import run_module
    except ImportError:                 # the shared table printer is not there: print plainly
        for one in measure():
            print(one)
    else:
        run_module("lecture", measure, quick="--quick" in sys.argv)
