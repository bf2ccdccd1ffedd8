"""An IKProblem whose residual and Jacobian are CasADi Functions built once.

``CompiledIKProblem`` is ``IKProblem`` (``autograder.lab.solvers``), the same
to rounding (tested to 1e-12), with the tips built once symbolically
(``autograder.lab.symbolic_fk.symbolic_tips``) as two CasADi Functions::

    tips(A)            -> x(A)               (3k,)
    tips_jacobian(A)   -> x(A), dx/dA(A)     (3k,), (3k, 3m)

The targets are not baked in, so the Functions are cached per (skeleton, b)
and reused when only the targets move. The solvers run unchanged on it; the
last evaluation is remembered, so one iteration computes it once.
Design notes: docs/internals.md, section autograder/lab/compiled_ik.py.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .symbolic_fk import symbolic_tips
from .solvers import IKProblem

_FUNCTIONS = {}          # fingerprint of (skeleton, b) -> (tips, tips_jacobian)
_CACHE_SIZE = 32


def _fingerprint(skeleton, b) -> bytes:
    """What the symbolic tips depend on: parents, lengths, rest frames and b (not the angles)."""
    parts = [np.asarray(b, dtype=np.int64).tobytes()]
    for bone in skeleton:
        parts.append(np.array([bone.parent_index, bone.length], dtype=float).tobytes())
        parts.append(np.asarray(bone.rest_T, dtype=float).tobytes())
    return b"".join(parts)


class _Evaluation:
    """A CasADi Function of A bound to numpy arrays: ``evaluate(A)`` fills ``outputs`` in place.

    CasADi's buffer interface reads and writes the numpy memory directly,
    which saves converting its own matrices on every call (most of the cost
    for rigs of a few dozen bones).
    """

    def __init__(self, function):
        self.angles = np.zeros(function.size1_in(0))
        # CasADi stores matrices column by column: a (rows, columns) output is
        # the transpose of a C-ordered (columns, rows) numpy array.
        self.outputs = [np.zeros((function.size2_out(k), function.size1_out(k)))
                        for k in range(function.n_out())]
        self._buffer, self._trigger = function.buffer()
        self._buffer.set_arg(0, memoryview(self.angles))
        for k, output in enumerate(self.outputs):
            self._buffer.set_res(k, memoryview(output))

    def evaluate(self, A):
        self.angles[:] = A
        self._trigger()
        return [output.T for output in self.outputs]


def compiled_tips(skeleton, b):
    """``(tips, tips_jacobian)``: CasADi Functions of the angles A (3m,), built once per (skeleton, b).

    Parameters
    ----------
    skeleton : list of m kinlib.Bone
        Only ``parent_index``, ``rest_T`` and ``length`` are used.
    b : (k,) array_like of int
        Effector bones.

    Returns
    -------
    tips : casadi.Function
        ``tips(A)`` is ``transformed_tips`` of the skeleton posed at A, (3k, 1).
    tips_jacobian : casadi.Function
        ``tips_jacobian(A)`` returns ``(x, J)``: the tips and their Jacobian
        (3k, 3m, dense), per degree as in the assignment.
    """
    key = _fingerprint(skeleton, b)
    if key not in _FUNCTIONS:
        A, x = symbolic_tips(skeleton, b)
        tips = ca.Function("tips", [A], [x])
        tips_jacobian = ca.Function("tips_jacobian", [A], [x, ca.densify(ca.jacobian(x, A))])
        if len(_FUNCTIONS) >= _CACHE_SIZE:
            _FUNCTIONS.pop(next(iter(_FUNCTIONS)))
        _FUNCTIONS[key] = (tips, tips_jacobian)
    return _FUNCTIONS[key]


@dataclass
class CompiledIKProblem(IKProblem):
    """``IKProblem(skeleton, b, targets)`` with CasADi-compiled residual and Jacobian.

    Parameters
    ----------
    skeleton : list of m kinlib.Bone
        Its angles are not used (A is the unknown); limits give ``project``.
    b : (k,) array_like of int
        Effector bones.
    targets : (3k,) or (k, 3) array_like of float
        Where the effectors' tips should go.

    Same attributes and methods as IKProblem (``residual`` (3k,),
    ``jacobian`` (3k, 3m), ``energy``, ``gradient`` (3m,), ``project``,
    ``lower``, ``upper``) and the same values to rounding. A wrong number of
    targets or of angles raises ValueError naming the argument.
    """

    def __post_init__(self):
        super().__post_init__()
        if self.targets.size != 3 * self.b.size:
            raise ValueError(f"CompiledIKProblem: targets must hold 3 numbers per effector "
                             f"({3 * self.b.size}), got {self.targets.size}")
        tips, tips_jacobian = compiled_tips(self.skeleton, self.b)
        self._tips, self._tips_jacobian = _Evaluation(tips), _Evaluation(tips_jacobian)
        self._last_A = None          # angles of the last evaluation and what it gave
        self._last_x = None
        self._last_J = None

    def moved_to(self, targets) -> "CompiledIKProblem":
        """The same skeleton and effectors towards new ``targets`` (reuses the compiled Functions)."""
        return CompiledIKProblem(self.skeleton, self.b, targets)

    def _evaluate(self, A, with_jacobian: bool):
        A = np.asarray(A, dtype=float).reshape(-1)
        if A.size != self.lower.size:
            raise ValueError(f"CompiledIKProblem: A must hold 3 angles per bone ({self.lower.size}),"
                             f" got {A.size}")
        same = self._last_A is not None and np.array_equal(A, self._last_A)
        if with_jacobian and not (same and self._last_J is not None):
            x, J = self._tips_jacobian.evaluate(A)
            self._last_A, self._last_x, self._last_J = A.copy(), x.reshape(-1).copy(), J.copy()
        elif not same:
            x, = self._tips.evaluate(A)
            self._last_A, self._last_x, self._last_J = A.copy(), x.reshape(-1).copy(), None
        return self._last_x, self._last_J

    def residual(self, A) -> np.ndarray:
        return self._evaluate(A, False)[0] - self.targets

    def jacobian(self, A) -> np.ndarray:
        return self._evaluate(A, True)[1].copy()      # a copy: the caller may change it

    def energy(self, A) -> float:
        r = self.residual(A)
        return float(r @ r)

    def gradient(self, A) -> np.ndarray:
        x, J = self._evaluate(A, True)
        return 2 * J.T @ (x - self.targets)
