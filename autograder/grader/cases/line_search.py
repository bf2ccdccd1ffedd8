"""Cases for line_search, judged by what the spec promises.

``cases(rng)`` covers each branch of the spec (kinlib/assignment/line_search.py)
with the case that separates it from its most likely wrong neighbour.
``sigma_check`` judges a reply by the promise, not by the reference's value: the
answer must be 0 or one of max_step, max_step/2, ... that strictly lowers f after
projection, with every larger candidate not lowering it. Returning 0 is right
only if none of the first MIN_HALVINGS + 1 candidates lowers f (a solver's cap
may be anywhere from 30 to 100 halvings).
Design notes: docs/internals.md, section autograder/grader/cases/line_search.py.
"""
import numpy as np

from autograder import reference
from kinlib.assignment.line_search import MIN_HALVINGS
from kinlib.toy_energies import Box, Quadratic

from .common import Case, Reply, bundled, posed, random_pose

# The rule: autograder/grader/cases/common.py, "tolerances". Exact: σ is one of the
# candidates max_step / 2^k, compared as it is.
RELATIVE_TOLERANCE = {"sigma": 0.0}
MOST_HALVINGS = 100


def sigma_check(f, proj_z, z, dz, max_step):
    energy = f(z)
    candidates = [max_step * 0.5**k for k in range(MOST_HALVINGS + 1)]
    lowers = [f(proj_z(z + s * dz)) < energy for s in candidates]
    first = next((k for k, ok in enumerate(lowers) if ok), None)

    def check(reply: Reply, case):
        if reply.error:
            return False, reply.error
        try:
            sigma = float(reply.value)
        except (TypeError, ValueError):
            return False, f"expected a number σ, got {reply.value!r:.100}"
        if reply.inputs_changed:
            return False, "z or dz was changed by the line search"
        if sigma == 0:
            if first is not None and first <= MIN_HALVINGS:
                return False, (f"returned 0, but σ = max_step/2^{first} = {candidates[first]:.6g} "
                               "lowers f (at least 30 halvings must be tried)")
            return True, "correctly found no step that lowers f"
        if sigma not in candidates:
            return False, f"σ = {sigma:.12g} is not max_step/2^k for any k in 0..{MOST_HALVINGS}"
        k = candidates.index(sigma)
        if not lowers[k]:
            return False, (f"σ = max_step/2^{k} = {sigma:.6g} does not strictly lower f "
                           f"(f(z) = {energy:.12g}, after the step {f(proj_z(z + sigma * dz)):.12g})")
        if first < k:
            return False, (f"σ = max_step/2^{k}, but the larger σ = max_step/2^{first} = "
                           f"{candidates[first]:.6g} already lowers f: halve only until it does")
        return True, f"σ = max_step/2^{k}, the first that lowers f"
    return check


def _case(name, f, proj_z, z, dz, max_step, note, visible=True):
    z, dz = np.asarray(z, dtype=float), np.asarray(dz, dtype=float)
    return Case(id=f"line_search/{name}", function="line_search",
                args=(f, proj_z, z, dz, float(max_step)), note=note, visible=visible,
                check=sigma_check(f, proj_z, z, dz, float(max_step)))


def cases(rng):
    a = np.array([1.0, -2.0, 0.5])
    free = Box(-np.inf, np.inf)
    lamp, hand = bundled("desk-lamp"), bundled("hand")
    result = [
        _case("first-try-lowers", Quadratic(a), free, np.zeros(3), a * 1e-4, 10000,
              "max_step itself lowers f: return it"),
        _case("needs-halvings", Quadratic(a), free, np.zeros(3), a, 10000,
              "a descent direction that needs 13 halvings"),
        _case("needs-26-halvings", Quadratic(a), free, np.zeros(3), a * 1e4, 10000,
              "a long direction: σ must come down to 10000/2^26 (a cap below 30 gives up too soon)"),
        _case("uphill-direction", Quadratic(a), free, np.zeros(3), -a, 10000,
              "dz goes uphill: no step lowers f, return 0 (and stop)"),
        _case("projection-makes-it-flat", Quadratic([5.0, 0.0, 0.0]),
              Box([-1, 0, 0], [1, 0, 0]), np.array([1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]),
              10000, "the limits stop the step: f is unchanged, which is not lower"),
        _case("small-max-step", Quadratic(a), free, np.zeros(3), a, 0.75,
              "max_step = 0.75 already lowers f"),
        _case("starts-away-from-zero", Quadratic(a), free, a + [0.3, -0.2, 0.1], [-0.3, 0.2, -0.1],
              10000, "z ≠ 0: the step is taken from z (σ = 10000/2^13 lands beyond the minimum, lower still)"),
    ]
    for name, rig in (("lamp", lamp), ("hand", hand)):
        b = rig.ik_constraints
        target = reference.transformed_tips(posed(rig.skeleton, random_pose(rng, rig.skeleton)), b)
        f, grad_f, proj_z = reference.end_effectors_objective_and_gradient(rig.skeleton, b, target)
        z = random_pose(rng, rig.skeleton)
        result.append(_case(f"{name}-ik-gradient", f, proj_z, z, -grad_f(z), 10000,
                            f"IK energy of the {name}, along minus the gradient", visible=name == "lamp"))
    return result
