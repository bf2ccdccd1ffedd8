"""The compiled IK (autograder.lab.native) against hostile calls through its Python API.

Issue 24, D9. Each attack was found from outside: NativeIK's public arrays
changed after construction segfaulted the process (ik_solve.c read through
the indices unchecked); ``iterations=-5`` raised IndexError; NaN in a rest
transform or a length gave E = inf silently; limits of +inf below gave
infinite angles; 400 bones x 2,000 effectors ran for minutes and Ctrl-C did
nothing while in C. Each test makes the attack, then asserts that it failed
and harmed nothing else: an honest solve afterwards is still right. The
attacks that used to crash run in a child process, so that a segfault fails
the test instead of killing pytest.

docs/security.md ("The compiled IK's Python API") says what stops each one.
"""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import kinlib
from autograder import reference
from autograder.lab import solvers
from autograder.lab.native import NativeIK, checks, library
from conftest import REPO, require
from kinlib.random_skeleton import random_pose, random_skeleton

SAME = 1e-10        # as tests/lab/test_native_ik.py: angles relative to max(1, |z|)
BIG_BONES, BIG_EFFECTORS = 400, 2000


@pytest.fixture(scope="module")
def compiled_library():
    require(library.load() is not None, f"no compiled IK solver: {library.why_not()}")
    return library.load()


def reachable(skeleton, b, seed):
    pose = random_pose(np.random.default_rng(seed), skeleton)
    return reference.transformed_tips(reference.copy_skeleton_at(skeleton, pose), b)


@pytest.fixture(scope="module")
def arm(compiled_library):
    """The robot arm's NativeIK (the attacks in this process are made on it) and an honest check."""
    rig = kinlib.bundled_rig("robot-arm")
    b = [len(rig.skeleton) - 1]
    targets = reachable(rig.skeleton, b, 0)
    python = solvers.levenberg_marquardt(solvers.IKProblem(rig.skeleton, b, targets), 50,
                                         np.zeros(3 * len(rig.skeleton)))
    solver = NativeIK(rig.skeleton, b)

    def still_honest():
        """An honest solve on the attacked solver takes the Python solver's steps."""
        run = solver.solve(targets, iterations=50)
        assert run.stopped_by == "" and len(run.energies) == len(python.energies)
        assert np.abs(run.angles - python.angles).max() <= SAME * max(1.0, np.abs(python.angles).max())
        assert run.energy < 1e-20

    solver.still_honest = still_honest
    return solver


@pytest.fixture(scope="module")
def big_rig():
    """400 random bones and 2,000 effectors (bones repeat): one iteration takes seconds."""
    rng = np.random.default_rng(0)
    return random_skeleton(rng, BIG_BONES), rng.integers(0, BIG_BONES, BIG_EFFECTORS)


def child(code: str, timeout: float = 120) -> subprocess.CompletedProcess:
    """Run ``code`` in a fresh Python in the repository (a crash there fails the test, not pytest)."""
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=REPO, capture_output=True,
                          text=True, timeout=timeout)


def last_json(run: subprocess.CompletedProcess):
    assert run.returncode == 0, f"child exited with {run.returncode}:\n{run.stderr[-3000:]}"
    return json.loads(run.stdout.strip().splitlines()[-1])


# ---- the arrays the C reads ----------------------------------------------------------

def test_changing_the_solvers_arrays_or_bones_is_refused_and_changes_no_solve(compiled_library):
    run = child("""
        import json, numpy as np, kinlib
        from autograder import reference
        from autograder.lab.native import NativeIK
        rig = kinlib.bundled_rig("hand")
        bones = [bone.copy() for bone in rig.skeleton]
        solver = NativeIK(bones, rig.ik_constraints)
        targets = reference.transformed_tips(reference.copy_skeleton_at(rig.skeleton, np.full(60, 5.0)),
                                             rig.ik_constraints)
        before = solver.solve(targets, iterations=50, starts=3)
        refused = {}
        for name in ("order", "parent", "rest", "length", "lower", "upper", "effectors"):
            array = getattr(solver, name)
            try:
                array[...] = 10**6                     # used to be the C's own array: a segfault
                refused[name + " written"] = False
            except ValueError:
                refused[name + " written"] = True
            array.flags.writeable = True               # a copy of its own: allowed, and changes nothing
            array[...] = 10**6
            try:
                setattr(solver, name, np.full(array.shape, 10**6))
                refused[name + " replaced"] = False
            except AttributeError:
                refused[name + " replaced"] = True
        for bone in bones + solver.skeleton + solver.problem.skeleton:    # the bones given, and copies
            bone.parent_index = 10**6
            bone.rest_T[:] = np.nan
        after = solver.solve(targets, iterations=50, starts=3)
        print(json.dumps({"refused": refused, "same": after.angles.tobytes() == before.angles.tobytes()
                          and after.energies == before.energies}))
        """)
    result = last_json(run)                          # exit 0: no segfault
    assert all(result["refused"].values()), result["refused"]
    assert result["same"]                            # bit for bit the solve before the attacks


def test_out_of_range_indices_given_straight_to_ik_solve_return_an_error_code(compiled_library):
    # The C checks what the Python already checked, for callers that go around it: each case
    # must return its status (and the index at fault), never read out of bounds.
    run = child("""
        import ctypes, json, math, numpy as np, kinlib
        from autograder.lab.native import NativeIK, library
        from kinlib.assignment.line_search import MAX_HALVINGS
        lib = library.load()
        rig = kinlib.bundled_rig("robot-arm")
        solver = NativeIK(rig.skeleton, [6])
        m = 7

        def call(edit=lambda a: None, **numbers):
            a = dict(order=np.array(solver.order), parent=np.array(solver.parent), rest=np.array(solver.rest),
                     length=np.array(solver.length), lower=np.array(solver.lower),
                     upper=np.array(solver.upper), effector=np.array(solver.effectors),
                     targets=np.array([0.3, 0.2, 0.5]), start_points=np.zeros(3 * m), z_out=np.zeros(3 * m),
                     energies=np.zeros(101), seconds=np.zeros(101), info=np.zeros(6, dtype=np.int_))
            edit(a)
            fields = dict(m=m, k=1, method=1, iterations=100, tolerance=1e-13, converged=1e-30, enough=1e-20,
                          stall_window=0, stall_ratio=0.5, max_halvings=MAX_HALVINGS, starts=1, capacity=101,
                          time_limit=10.0)
            fields.update(numbers)
            pointers = {name: None if array is None else array.ctypes.data for name, array in a.items()}
            status = lib.ik_solve_call(ctypes.byref(library.IKCall(**fields, **pointers)))
            return [status, int(a["info"][5]), float(np.sum(a["z_out"] ** 2))]

        def put(name, index, value):
            def edit(a):
                a[name].reshape(-1)[index] = value
            return edit

        def twice(a):
            a["order"][1] = a["order"][0]

        def cycle(a):                 # bone 1's parent is bone 2, whose parent is bone 1
            a["parent"][1] = 2

        def no_targets(a):
            a["targets"] = None

        cases = {
            "parent 99": call(put("parent", 3, 99)), "parent -2": call(put("parent", 3, -2)),
            "parent itself": call(put("parent", 3, 3)), "parents in a cycle": call(cycle),
            "order twice": call(twice), "order 7": call(put("order", 2, 7)),
            "effector 7": call(put("effector", 0, 7)), "effector -1": call(put("effector", 0, -1)),
            "rest NaN": call(put("rest", 2 * 16 + 3, math.nan)), "length inf": call(put("length", 4, math.inf)),
            "lower NaN": call(put("lower", 5, math.nan)), "lower > upper": call(put("lower", 3, 1e6)),
            "lower +inf": call(put("lower", 3, math.inf)), "upper -inf": call(put("upper", 3, -math.inf)),
            "target NaN": call(put("targets", 2, math.nan)), "start inf": call(put("start_points", 4, math.inf)),
            "target 1e200": call(put("targets", 0, 1e200)),
            "m 0": call(m=0), "k 0": call(k=0), "m and k huge": call(m=1 << 20, k=1 << 20),
            "iterations -5": call(iterations=-5), "starts 0": call(starts=0), "capacity -1": call(capacity=-1),
            "max_halvings -1": call(max_halvings=-1), "method 7": call(method=7), "targets NULL": call(no_targets),
            "time_limit 0": call(time_limit=0.0), "time_limit NaN": call(time_limit=math.nan),
            "stall_window 33": call(stall_window=33),
            "honest": call(),
        }
        print(json.dumps(cases))
        """)
    cases = last_json(run)
    expected = {"parent 99": (-7, 3), "parent -2": (-7, 3), "parent itself": (-7, 3), "parents in a cycle": (-7, None),
                "order twice": (-6, 1), "order 7": (-6, 2), "effector 7": (-8, 0), "effector -1": (-8, 0),
                "rest NaN": (-9, 2), "length inf": (-9, 4), "lower NaN": (-10, 5), "lower > upper": (-10, 3),
                "lower +inf": (-10, 3), "upper -inf": (-10, 3), "target NaN": (-3, 2), "start inf": (-4, 0),
                "target 1e200": (-11, 0), "stall_window 33": (-2, -1)}
    expected.update({name: (-5, -1) for name in ("m 0", "k 0", "m and k huge", "iterations -5", "starts 0",
                                                 "capacity -1", "max_halvings -1", "method 7", "targets NULL",
                                                 "time_limit 0", "time_limit NaN")})
    for name, (status, fault) in expected.items():
        assert cases[name][0] == status, (name, cases[name])
        assert fault is None or cases[name][1] == fault, (name, cases[name])
        assert cases[name][2] == 0.0, (name, "z_out written on an error")
    assert cases["honest"][0] == 0 and cases["honest"][2] > 0       # the same process still solves


# ---- what a solve is given -------------------------------------------------------

@pytest.mark.parametrize("option, value, fragment", [
    ("iterations", -5, "iterations must be in 1..100000"),
    ("iterations", 0, "iterations must be in 1..100000"),
    ("iterations", 10**6, "iterations must be in 1..100000"),
    ("iterations", 1.5, "iterations must be an integer"),
    ("iterations", "100", "iterations must be an integer"),
    ("starts", 0, "starts must be in 1..1000"),
    ("starts", 10**4, "starts must be in 1..1000"),
    ("seed", -1, "seed must be in 0.."),
    ("stall_window", 33, "stall_window must be in 0..32"),
    ("tolerance", math.nan, "tolerance must be a finite number >= 0"),
    ("tolerance", "x", "tolerance must be a finite number >= 0"),
    ("converged", math.inf, "converged must be a finite number >= 0"),
    ("enough", -1.0, "enough must be a finite number >= 0"),
    ("stall_ratio", math.nan, "stall_ratio must be a finite number >= 0"),
    ("record_iterates", "yes", "record_iterates must be True or False"),
    ("time_limit", 0, "time_limit must be > 0"),
    ("time_limit", -1.0, "time_limit must be a finite number"),
    ("time_limit", math.nan, "time_limit must be a finite number"),
    ("method", "BFGS", "method must be one of"),
])
def test_a_bad_option_is_a_value_error_naming_it(arm, option, value, fragment):
    with pytest.raises(ValueError, match=f"NativeIK.solve: {fragment}"):
        arm.solve([0.3, 0.2, 0.5], **{option: value})
    arm.still_honest()


def test_solves_that_would_record_too_much_are_refused(arm):
    with pytest.raises(ValueError, match=r"starts \* \(iterations \+ 1\) = 100001000 energies"):
        arm.solve([0.3, 0.2, 0.5], starts=1000, iterations=100_000)
    hand = kinlib.bundled_rig("hand")
    with pytest.raises(ValueError, match="record_iterates would keep 30000000 angles"):   # 240 MB
        NativeIK(hand.skeleton, hand.ik_constraints).solve(np.zeros(15), starts=5, iterations=99_999,
                                                           record_iterates=True)
    arm.still_honest()


@pytest.mark.parametrize("targets, z0, fragment", [
    ([np.nan, 0, 0], None, r"targets must be finite numbers \(targets\[0\] is not\)"),
    ([0, 0, np.inf], None, r"targets must be finite numbers \(targets\[2\] is not\)"),
    ([1e200, 0, 0], None, "the energy at start 0 is not finite"),
    ([0, 1j, 0], None, "targets must be 3 real numbers"),
    (["a", "b", "c"], None, "targets must be 3 real numbers"),
    ([[0.3, 0.2]], None, r"targets must be 3 numbers \(3 per effector\), got shape \(1, 2\)"),
    ([0.3, 0.2, 0.5], np.r_[np.zeros(4), np.nan, np.zeros(16)], "z0 must be finite angles"),
    ([0.3, 0.2, 0.5], np.zeros(5), r"z0 must be 21 numbers"),
])
def test_targets_or_a_start_that_are_not_finite_numbers_are_value_errors_naming_them(arm, targets, z0, fragment):
    with pytest.raises(ValueError, match=fragment):
        arm.solve(targets, z0)
    arm.still_honest()


def modified(rig_name, bone, **fields):
    """A copy of a bundled rig's bones with ``fields`` of ``bone`` changed (arrays filled with the value)."""
    skeleton = [b.copy() for b in kinlib.bundled_rig(rig_name).skeleton]
    for name, value in fields.items():
        if isinstance(getattr(skeleton[bone], name), np.ndarray):
            getattr(skeleton[bone], name)[...] = value
        else:
            setattr(skeleton[bone], name, value)
    return skeleton


@pytest.mark.parametrize("fields, fragment", [
    ({"rest_T": np.nan}, r"skeleton\[2\]\.rest_T is not finite"),
    ({"length": np.nan}, r"skeleton\[2\]\.length is not finite"),
    ({"length": np.inf}, r"skeleton\[2\]\.length is not finite"),
    ({"xzx_min": np.nan}, r"skeleton\[2\] angle 0: the limits"),
    ({"xzx_min": 10.0, "xzx_max": -10.0}, r"skeleton\[2\] angle 0: the limits"),
    ({"xzx_min": np.inf, "xzx_max": np.inf}, r"skeleton\[2\] angle 0: the limits"),
    ({"xzx_min": -np.inf, "xzx_max": -np.inf}, r"skeleton\[2\] angle 0: the limits"),
    ({"parent_index": 99}, r"skeleton\[2\]\.parent_index: 99 is not -1 or a bone index"),
    ({"parent_index": 3}, r"skeleton\[\d\]\.parent_index: bone \d is on a cycle"),
])
def test_a_bone_no_solve_could_use_is_refused_naming_the_bone_and_field(arm, fields, fragment):
    with pytest.raises(ValueError, match=fragment):
        NativeIK(modified("robot-arm", 2, **fields), [6])
    arm.still_honest()


@pytest.mark.parametrize("effectors, fragment", [
    ([1.5], "effectors must be integer bone indices"),
    ([7], r"effectors must be bone indices in 0..6"),
    ([-1], r"effectors must be bone indices in 0..6"),
    ([], "effectors is empty"),
])
def test_effectors_that_are_not_bone_indices_are_refused(arm, effectors, fragment):
    with pytest.raises(ValueError, match=fragment):
        NativeIK(kinlib.bundled_rig("robot-arm").skeleton, effectors)
    arm.still_honest()


def test_infinite_limits_mean_no_limit_and_the_angles_stay_finite(compiled_library):
    rig = kinlib.bundled_rig("tentacle")
    skeleton = [bone.copy() for bone in rig.skeleton]
    for bone in skeleton:
        bone.xzx_min[:], bone.xzx_max[:] = -np.inf, np.inf
    b = rig.ik_constraints
    solver = NativeIK(skeleton, b)
    targets = reachable(rig.skeleton, b, 1)
    for goal in (targets, 10 * targets):                   # reachable, and far out of reach
        for method in ("GN", "LM"):
            run = solver.solve(goal, method=method, iterations=60, starts=4)
            assert np.isfinite(run.angles).all() and np.isfinite(run.energies).all(), method
    python = solvers.levenberg_marquardt(solvers.IKProblem(skeleton, b, targets), 60, np.zeros(3 * len(skeleton)))
    compiled = solver.solve(targets, iterations=60)
    assert np.abs(compiled.angles - python.angles).max() <= SAME * max(1.0, np.abs(python.angles).max())


def test_a_skeleton_too_big_for_the_workspace_is_refused_before_anything_is_allocated(arm):
    chain = [kinlib.Bone(parent_index=i - 1, length=0.1) for i in range(1000)]
    with pytest.raises(ValueError, match="1000 bones and 10000 effectors need .* MiB of workspace"):
        NativeIK(chain, np.arange(10_000) % 1000)
    arm.still_honest()


# ---- long solves ------------------------------------------------------------------

def test_a_long_solve_stops_at_its_time_limit_with_the_best_angles_so_far(arm, big_rig):
    skeleton, b = big_rig
    solver = NativeIK(skeleton, b)
    targets = np.random.default_rng(1).normal(size=(BIG_EFFECTORS, 3))
    with pytest.warns(RuntimeWarning, match="stopped at the time limit of 0.2 s"):
        run = solver.solve(targets, iterations=100, time_limit=0.2)
    assert run.stopped_by == "time limit"
    assert np.isfinite(run.angles).all() and run.energy <= run.energies[0]
    # the angles returned are an iterate the solve took (not a half-computed step), E as recorded
    assert solvers.IKProblem(skeleton, b, targets).energy(run.angles) == pytest.approx(run.energy, rel=1e-9)
    arm.still_honest()


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of process ``pid`` (from /proc)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def test_ctrl_c_interrupts_a_long_compiled_solve(compiled_library):
    require(Path("/proc/self/stat").is_file(), "no /proc: cannot tell when the child is computing")
    code = textwrap.dedent(f"""
        import sys, traceback, numpy as np
        from autograder.lab.native import NativeIK
        from kinlib.random_skeleton import random_skeleton
        rng = np.random.default_rng(0)
        solver = NativeIK(random_skeleton(rng, {BIG_BONES}), rng.integers(0, {BIG_BONES}, {BIG_EFFECTORS}))
        targets = rng.normal(size=({BIG_EFFECTORS}, 3))
        print("started", flush=True)
        try:
            solver.solve(targets, iterations=100, time_limit=None)       # hours, without Ctrl-C
            print("returned", flush=True)
        except KeyboardInterrupt:
            print("KeyboardInterrupt in", traceback.extract_tb(sys.exc_info()[2])[-1].line, flush=True)
            raise
        """)
    process = subprocess.Popen([sys.executable, "-c", code], cwd=REPO, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    try:
        assert process.stdout.readline().strip() == "started"
        # Wait for the state "inside the compiled solve": the Python before it takes microseconds,
        # so once the child has computed for 0.2 s of CPU since "started", it is in C.
        computing_since = cpu_seconds(process.pid)
        deadline = time.monotonic() + 60
        while cpu_seconds(process.pid) < computing_since + 0.2:
            assert process.poll() is None and time.monotonic() < deadline, "the child never started solving"
            time.sleep(0.01)
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=60)      # generous: the C answers within milliseconds
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    assert "KeyboardInterrupt in status = self._library.ik_solve_call" in out, (out, err[-2000:])
    assert "returned" not in out and err.rstrip().endswith("KeyboardInterrupt")
    assert process.returncode != 0


@pytest.mark.filterwarnings("ignore:NativeIK.solve. stopped at the time limit")
def test_a_compiled_solve_lets_other_python_threads_run(compiled_library, big_rig):
    # The lecture page solves in a worker thread (LatestOnly) while the kernel's thread takes
    # the mouse moves: the solve must not hold the GIL (ik_solve releases it, library.py).
    skeleton, b = big_rig
    solver = NativeIK(skeleton, b)
    targets = np.random.default_rng(2).normal(size=(BIG_EFFECTORS, 3))
    entering, result = threading.Event(), {}

    def solve():
        entering.set()
        result["run"] = solver.solve(targets, iterations=100, time_limit=0.5)

    worker = threading.Thread(target=solve)
    switch_interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-4)     # a thread waiting for the GIL gets it within 0.1 ms of it being free
    try:
        worker.start()
        entering.wait()
        loops = 0
        while worker.is_alive():
            loops += 1
        worker.join()
    finally:
        sys.setswitchinterval(switch_interval)
    assert result["run"].stopped_by == "time limit"
    # Had the solve held the GIL for its 0.5 s, this loop would have run only around it (0.1 ms
    # each side: a thousand loops or so); with the GIL released it runs all along.
    assert loops > 50_000, loops


def test_two_threads_solving_on_one_solver_each_get_their_own_answer(compiled_library):
    rig = kinlib.bundled_rig("hand")
    b = rig.ik_constraints
    solver = NativeIK(rig.skeleton, b)
    goals = [reachable(rig.skeleton, b, seed) for seed in (3, 4)]
    expected = [solver.solve(goal, iterations=30).angles for goal in goals]
    wrong = []

    def solve_many(which):
        for _ in range(150):
            if not np.array_equal(solver.solve(goals[which], iterations=30).angles, expected[which]):
                wrong.append(which)

    threads = [threading.Thread(target=solve_many, args=(which,)) for which in (0, 1)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert wrong == []


# ---- honest solves -----------------------------------------------------------------

@pytest.mark.parametrize("name", kinlib.BUNDLED_RIGS)
def test_honest_solves_still_take_the_python_solvers_steps(compiled_library, name):
    # (tests/lab/test_native_ik.py compares every iterate on every rig; this is the short version
    # kept beside the attacks, which must not have changed an honest answer)
    rig = kinlib.bundled_rig(name)
    b = rig.ik_constraints if rig.ik_constraints.size else np.array([len(rig.skeleton) - 1])
    solver = NativeIK(rig.skeleton, b)
    compared = 0
    for seed in range(3):
        targets = reachable(rig.skeleton, b, seed)
        z0 = np.zeros(3 * len(rig.skeleton))
        for method, python_solver in (("GN", solvers.gauss_newton), ("LM", solvers.levenberg_marquardt)):
            python = python_solver(solvers.IKProblem(rig.skeleton, b, targets), 25, z0)
            if python.energy >= 1e-10:        # a limit-pinned KKT point: rounding decides (test_native_ik)
                continue
            run = solver.solve(targets, z0, method=method, iterations=25)
            assert run.stopped_by == "" and abs(len(run.energies) - len(python.energies)) <= 1
            assert np.abs(run.angles - python.angles).max() <= SAME * max(1.0, np.abs(python.angles).max())
            compared += 1
    assert compared >= 2, f"{name}: only {compared} of 6 runs reached E < 1e-10 in Python"
