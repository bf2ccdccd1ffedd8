"""IK in one compiled call: Gauss-Newton and Levenberg-Marquardt in C.

The same algorithm as ``autograder.lab.solvers``, step for step, runs in C
(``ik_solve.c``): the whole solve, FK and Jacobian included, in one call.
tests/lab/test_native_ik.py checks it takes the same iterates to 1e-10::

    from autograder.lab.native import solve
    run = solve(rig.skeleton, effectors, targets, z0, method="LM", iterations=5)
    run.angles, run.energy, run.energies, run.seconds     # a solvers.Run

``gauss_newton(problem, iterations, z0)`` and ``levenberg_marquardt(problem,
iterations, z0, starts=...)`` are drop-ins for the solvers of the same name.
``solve`` keeps the prepared skeleton (``NativeIK``) per (skeleton, effectors);
one solve at a time per NativeIK (a lock). Arguments are checked first
(``checks.py``); a solve stops at ``time_limit`` and on Ctrl-C (``library.py``).
Without a C compiler the same calls run the Python solvers (``available()``,
``library.why_not()``): only slower. Students never need it.
Design notes: docs/internals.md, section autograder/lab/native/__init__.py.
"""
from __future__ import annotations

import ctypes
import math
import struct
import threading
import time
import warnings
from dataclasses import dataclass

import numpy as np

from kinlib.assignment.line_search import MAX_HALVINGS

from .. import solvers
from . import checks, library

METHODS = {"GN": 0, "LM": 1}
NAMES = {"GN": "Gauss-Newton", "LM": "Levenberg-Marquardt"}
# The multi-start policy the benchmarks chose (tests/benchmarks/bench_peers.py): up to 16
# starts, a start given up once 3 iterations lowered E by less than 10 % while E >= enough.
# On 100 reachable targets per bundled rig: 100 % solved, on average 1.03-1.6 starts, and the
# mean time per solve a third of running every start to its KKT point (measured 16 Dec 2026).
MULTI_START = {"starts": 16, "stall_window": 3, "stall_ratio": 0.9}
_INFO = ("recorded", "starts_run", "best_start", "iterations", "evaluations", "fault")
_PREPARED = {}
_CACHE_SIZE = 32


def available() -> bool:
    """True when the compiled solver is there (else ``solve`` runs the Python solvers)."""
    return library.load() is not None


@dataclass
class NativeRun(solvers.Run):
    """A ``solvers.Run`` with what the compiled solve also reports.

    iterates : (len(energies), 3m) array or None
        The angles after each recorded iteration (``record_iterates=True``).
    starts_run, best_start, iterations, evaluations : int
        Starts run, the one that gave ``angles``, iterations in all, FK evaluations in all.
    stopped_by : str
        "" or "time limit" (the solve's ``time_limit`` ran out: the best so far).
    """
    iterates: np.ndarray | None = None
    starts_run: int = 1
    best_start: int = 0
    iterations: int = 0
    evaluations: int = 0
    native: bool = True
    stopped_by: str = ""


class NativeIK:
    """A skeleton and its effector bones, as the arrays ``ik_solve.c`` reads.

    Parameters
    ----------
    skeleton : list of m kinlib.Bone
        ``parent_index``, ``rest_T``, ``length``, ``xzx_min``, ``xzx_max``
        are used (bones in any order); the angles are not. Copied: changing
        the bones afterwards changes nothing here.
    effectors : (k,) array_like of int
        The bones whose tips go to the targets (k >= 1).

    Raises
    ------
    ValueError
        Naming the bone and field (``checks.skeleton_arrays``): effectors not
        bone indices, a parent index out of range or on a cycle, a rest_T or
        length not finite, limits that admit no angle (-inf / +inf alone are
        no limit), or a skeleton too big for the compiled solve's workspace.

    The arrays the C reads are private, read-only copies owned by this
    object; ``order``, ``parent``, ``rest``, ``length``, ``lower``, ``upper``,
    ``effectors``, ``skeleton`` and ``problem`` give copies of them.
    """

    def __init__(self, skeleton, effectors):
        arrays = checks.skeleton_arrays(skeleton, effectors)
        self._order, self._parent, self._effectors = arrays["order"], arrays["parent"], arrays["effectors"]
        self._rest, self._length = arrays["rest"], arrays["length"]
        self._lower, self._upper = arrays["lower"], arrays["upper"]
        self._skeleton = [bone.copy() for bone in skeleton]         # for random starts and the fallback
        self._problem = solvers.IKProblem(self._skeleton, self._effectors, np.zeros(3 * self._effectors.size))
        m, k = len(self._skeleton), self._effectors.size
        self._library = library.load()
        self._lock = threading.Lock()  # one solve at a time: the buffers below are shared by the solves
        self._options = self._checked = None    # the last options solve was given, as checked
        self._random = {}              # (starts, seed) -> the random starts (the same every time)
        # buffers the compiled call reads and writes, kept (their addresses are passed as ints:
        # converting numpy arrays to ctypes pointers on every call cost more than a solve)
        self._targets, self._angles = np.zeros(3 * k), np.zeros(3 * m)
        self._points, self._energies, self._seconds = {}, np.empty(0), np.empty(0)
        self._info = np.zeros(len(_INFO), dtype=np.int_)
        if self._library is not None:
            checks.check_workspace(self._library.ik_workspace_doubles(m, k), m, k)
            self._hooks = library.python_hooks()
            self._call = library.IKCall(
                m=m, order=self._order.ctypes.data, parent=self._parent.ctypes.data,
                rest=self._rest.ctypes.data, length=self._length.ctypes.data, lower=self._lower.ctypes.data,
                upper=self._upper.ctypes.data, k=k, effector=self._effectors.ctypes.data,
                targets=self._targets.ctypes.data, max_halvings=MAX_HALVINGS, z_out=self._angles.ctypes.data,
                info=self._info.ctypes.data, hooks=ctypes.addressof(self._hooks))
            self._call_pointer = ctypes.pointer(self._call)

    @property
    def native(self) -> bool:
        """True when solves run compiled (False: the Python fallback)."""
        return self._library is not None

    # What the C reads, as copies (read-only, like the arrays they copy: writing to them is refused)
    order = property(lambda self: checks.read_only(self._order), doc="(m,) bone indices, parents first")
    parent = property(lambda self: checks.read_only(self._parent), doc="(m,) parent index or -1")
    rest = property(lambda self: checks.read_only(self._rest), doc="(m, 4, 4) rest_T")
    length = property(lambda self: checks.read_only(self._length), doc="(m,) bone lengths")
    lower = property(lambda self: checks.read_only(self._lower), doc="(3m,) lower limits (degrees)")
    upper = property(lambda self: checks.read_only(self._upper), doc="(3m,) upper limits (degrees)")
    effectors = property(lambda self: checks.read_only(self._effectors), doc="(k,) effector bones")

    @property
    def skeleton(self) -> list:
        """A copy of the bones this solver was made from."""
        return [bone.copy() for bone in self._skeleton]

    @property
    def problem(self) -> solvers.IKProblem:
        """A new ``IKProblem`` of a copy of the skeleton and the effectors (targets at 0)."""
        return solvers.IKProblem(self.skeleton, self.effectors, np.zeros(3 * self._effectors.size))

    def solve(self, targets, z0=None, *, method: str = "LM", iterations: int = 100, starts: int = 1,
              seed: int = 0, tolerance: float = 1e-13, converged: float = 1e-30,
              enough: float = solvers.REACHED, stall_window: int = 0, stall_ratio: float = 0.5,
              record_iterates: bool = False, time_limit: float | None = checks.TIME_LIMIT) -> NativeRun:
        """One IK solve, all iterations and starts in one compiled call.

        Parameters
        ----------
        targets : (k, 3) or (3k,) array_like of float
            Finite.
        z0 : (3m,) array_like or None
            The first start (projected onto the limits); None: the rest pose (zeros). Finite.
        method : "GN" or "LM"
            ``solvers.gauss_newton`` or ``solvers.levenberg_marquardt``, step for step.
        iterations : int
            At most this many iterations per start, 1..``checks.MAX_ITERATIONS``.
        starts : int
            z0, then ``starts - 1`` points of ``solvers.random_starts(..., seed)``;
            1..``checks.MAX_STARTS``, and ``starts * (iterations + 1)`` at most
            ``checks.MAX_RECORDED``.
        tolerance : float
            A start ends at a KKT point: ``projected_gradient_norm < tolerance``.
        converged : float
            A start ends when E < converged (the Python solvers: 1e-30).
        enough : float
            No further start once the best E < enough (default ``solvers.REACHED``).
        stall_window, stall_ratio : int, float
            Give a start up for the next one (never the last) when E >= enough and
            E > stall_ratio * (E stall_window iterations before): it is settling on a
            KKT point with E > 0. 0 (the default): never, as the Python solvers;
            ``MULTI_START`` holds the values the benchmarks chose. stall_window in 0..32.
        record_iterates : bool
            Keep the angles after every iteration (``run.iterates``).
        time_limit : float or None
            Seconds the compiled solve may take (checked about every millisecond
            of work); then it stops with the best angles so far,
            ``run.stopped_by == "time limit"`` and a RuntimeWarning. None: no limit.
            (The Python fallback runs without it, and Ctrl-C stops it as any Python.)

        Returns
        -------
        NativeRun (a solvers.Run): ``angles`` (3m,) the best end, ``energies``
        after each iteration of every start run as the best so far, ``seconds``
        since the call.

        Raises
        ------
        ValueError
            Naming the argument: a wrong shape, a number not finite, an option
            out of its range (``checks.check_options``).
        KeyboardInterrupt
            Ctrl-C during the compiled solve (in the main thread) stops it within
            about a millisecond of work.

        Tolerance, converged, enough and stall_ratio are finite numbers >= 0.
        One solve at a time per NativeIK: a second thread waits for the first.
        """
        begin = time.perf_counter()
        n, rows = self._lower.size, self._targets.size
        targets = checks.numbers(targets, "targets", rows, "3 per effector")
        if z0 is not None:
            z0 = checks.numbers(z0, "z0", n, "3 angles per bone")
        options = (method, iterations, starts, seed, tolerance, converged, enough, stall_window, stall_ratio,
                   record_iterates, time_limit)
        with self._lock:
            if options != self._options:
                # Checked and handed to the compiled call once for a run of solves with the same
                # options (a drag makes a hundred a second): together that costs less than setting
                # the call's fields on every solve did. (Equal values pass as the checked ones.)
                self._checked = checks.check_options(*options, METHODS, n)
                self._options = options
                if self._library is not None:
                    self._set_call_options(method, *self._checked, tolerance, converged, enough, stall_ratio,
                                           record_iterates, time_limit)
            iterations, starts, seed, stall_window = self._checked
            self._targets[:] = targets.reshape(-1)
            points, address = self._points_buffer(starts)
            points[0] = 0.0 if z0 is None else z0.reshape(-1)    # projected by the solve, as by the solvers
            if starts > 1:
                key = (starts, seed)
                if key not in self._random:
                    if len(self._random) >= _CACHE_SIZE:
                        self._random.clear()
                    self._random[key] = np.array(solvers.random_starts(self._problem, points[0], starts,
                                                                       seed)[1:])
                points[1:] = self._random[key]
            if self._library is None:
                if not (np.all(np.isfinite(self._targets)) and np.all(np.isfinite(points[0]))):
                    raise ValueError("NativeIK.solve: targets and z0 must be finite")
                return self._python_solve(self._targets.copy(), points.copy(), method, iterations, tolerance,
                                          enough, stall_window, stall_ratio, begin)
            iterates = None
            if record_iterates:
                iterates = np.empty((starts * (iterations + 1), n))
                self._call.iterates = iterates.ctypes.data
            offset = time.perf_counter() - begin
            status = self._library.ik_solve_call(self._call_pointer)      # Ctrl-C: KeyboardInterrupt here
            recorded, starts_run, best_start, iterations_done, evaluations, fault = self._info.tolist()
            if status != checks.SOLVED:
                stopped_by = self._stopped_by(status, fault, time_limit, iterations_done)
            else:
                stopped_by = ""
            return NativeRun(f"{NAMES[method]} (compiled)", self._angles.copy(),
                             self._energies[:recorded].tolist(), (self._seconds[:recorded] + offset).tolist(),
                             iterates=None if iterates is None else iterates[:recorded], starts_run=starts_run,
                             best_start=best_start, iterations=iterations_done, evaluations=evaluations,
                             stopped_by=stopped_by)

    def _set_call_options(self, method, iterations, starts, seed, stall_window, tolerance, converged, enough,
                          stall_ratio, record_iterates, time_limit):
        """Write the checked options into the compiled call (and the buffers they need)."""
        call, capacity = self._call, starts * (iterations + 1)
        if self._energies.size < capacity:
            self._energies, self._seconds = np.empty(capacity), np.empty(capacity)
            call.energies, call.seconds = self._energies.ctypes.data, self._seconds.ctypes.data
        call.iterates = None                # record_iterates: solve gives each call its own array
        call.method, call.iterations, call.starts = METHODS[method], iterations, starts
        call.start_points = self._points_buffer(starts)[1]
        call.tolerance, call.converged, call.enough = tolerance, converged, enough
        call.stall_window, call.stall_ratio, call.capacity = stall_window, stall_ratio, capacity
        call.time_limit = math.inf if time_limit is None else time_limit

    @staticmethod
    def _stopped_by(status, fault, time_limit, iterations_done) -> str:
        """For a status of ik_solve other than SOLVED: "time limit" (and a warning), else raise."""
        if status == checks.STOPPED_AT_TIME_LIMIT:
            warnings.warn(f"NativeIK.solve: stopped at the time limit of {time_limit} s after "
                          f"{iterations_done} iterations; returning the best angles so far", RuntimeWarning,
                          stacklevel=3)
            return "time limit"
        if status == checks.INTERRUPTED:        # (ctypes has raised the handler's exception already)
            raise KeyboardInterrupt
        raise checks.status_error(status, fault)

    def _points_buffer(self, starts):
        """(the kept (starts, 3m) buffer of start points, its address)."""
        if starts not in self._points:
            points = np.empty((starts, self._lower.size))
            self._points[starts] = points, points.ctypes.data
        return self._points[starts]

    def _python_solve(self, targets, points, method, iterations, tolerance, enough, stall_window,
                      stall_ratio, begin):
        """The fallback without a compiler: the Python solvers, the same multi-start rule.

        (It stops a start at E < 1e-30 as the Python solvers do, whatever ``converged``.)
        """
        problem = _RecordingProblem(self._skeleton, self._effectors, targets)
        best, run_count, iterations_done = None, 0, 0
        for start, z in enumerate(points):
            problem.iterates = []
            if method == "GN":
                run = solvers.gauss_newton(problem, iterations, z, tolerance=tolerance)
            else:
                run = solvers.levenberg_marquardt(problem, iterations, z, tolerance=tolerance)
            if stall_window and start + 1 < len(points):
                stalled = _stalled(run.energies, stall_window, stall_ratio, enough)
                if stalled is not None:
                    run.energies, run.seconds = run.energies[:stalled + 1], run.seconds[:stalled + 1]
                    run.angles = problem.iterates[stalled]
            run_count, iterations_done = start + 1, iterations_done + len(run.energies) - 1
            if best is None:
                best = NativeRun(f"{NAMES[method]} (Python fallback)", run.angles, run.energies,
                                 run.seconds, native=False)
            else:
                improved = run.energy < best.energy
                best.energies += list(np.minimum(run.energies, best.energy))
                best.seconds += [best.seconds[-1] + s for s in run.seconds]
                if improved:
                    best.angles, best.best_start = run.angles, start
            if best.energy < enough:
                break
        best.starts_run, best.iterations = run_count, iterations_done
        return best


class _RecordingProblem(solvers.IKProblem):
    """IKProblem remembering the angles of each Jacobian (the iterates, for the stall rule)."""

    iterates: list = None

    def jacobian(self, A):
        self.iterates.append(np.array(A, dtype=float))
        return super().jacobian(A)


def _stalled(energies, window, ratio, enough):
    """The first iteration k >= window at which ik_solve.c gives a start up, or None."""
    for k in range(window, len(energies) - 1):
        if energies[k] >= enough and energies[k] > ratio * energies[k - window]:
            return k
    return None


def _fingerprint(skeleton, effectors) -> bytes:
    """What a NativeIK depends on: effectors, parents, lengths, rest frames, limits (not the angles)."""
    parts = [np.asarray(effectors, dtype=np.int64).tobytes()]
    for bone in skeleton:
        parts += (struct.pack("<qd", bone.parent_index, bone.length),
                  np.asarray(bone.rest_T, dtype=float).tobytes(),
                  np.asarray(bone.xzx_min, dtype=float).tobytes(),
                  np.asarray(bone.xzx_max, dtype=float).tobytes())
    return b"".join(parts)


def prepared(skeleton, effectors) -> NativeIK:
    """The ``NativeIK`` of (skeleton, effectors), made once and kept (a few dozen at most)."""
    key = _fingerprint(skeleton, effectors)
    if key not in _PREPARED:
        if len(_PREPARED) >= _CACHE_SIZE:
            _PREPARED.pop(next(iter(_PREPARED)))
        _PREPARED[key] = NativeIK(skeleton, effectors)
    return _PREPARED[key]


def solve(skeleton, effectors, targets, z0=None, **options) -> NativeRun:
    """``prepared(skeleton, effectors).solve(targets, z0, **options)``: one IK solve in one line.

    See ``NativeIK.solve`` for the options (method "LM" or "GN", iterations,
    starts, seed, tolerance, converged, enough, stall_window, stall_ratio,
    record_iterates).
    """
    return prepared(skeleton, effectors).solve(targets, z0, **options)


def gauss_newton(problem, iterations: int, z0, *, tolerance: float = 1e-13) -> NativeRun:
    """Drop-in for ``solvers.gauss_newton(problem, iterations, z0)``, compiled.

    ``problem`` is an ``IKProblem`` (or ``CompiledIKProblem``): its skeleton,
    effectors ``b`` and ``targets`` are used. The same iterates, in one call.
    """
    return prepared(problem.skeleton, problem.b).solve(problem.targets, z0, method="GN",
                                                        iterations=iterations, tolerance=tolerance)


def levenberg_marquardt(problem, iterations: int, z0, *, starts: int = 1, seed: int = 0,
                        tolerance: float = 1e-13) -> NativeRun:
    """Drop-in for ``solvers.levenberg_marquardt(problem, iterations, z0, starts=, seed=)``, compiled.

    The drag-to-IK step of the lecture page in one line:
    ``levenberg_marquardt(problem, iterations, angles_shown)``.
    """
    return prepared(problem.skeleton, problem.b).solve(problem.targets, z0, method="LM",
                                                        iterations=iterations, starts=starts, seed=seed,
                                                        tolerance=tolerance)
