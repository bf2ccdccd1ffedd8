"""Cases for projected_gradient_descent: the path the spec fixes, and its promises.

Branches of the spec (kinlib/assignment/projected_gradient_descent.py), the wrong neighbour most
likely next to each, and the case that separates them:

| branch | plausible wrong neighbour | separated by |
|---|---|---|
| max_iters iterations | one fewer or one more | lamp-one-iteration, lamp-five-iterations |
| max_iters = 0: z itself, as a new array | the input array returned | zero-iterations |
| dz = −grad_f(z) | +grad_f (ascent) | quadratic-with-limits, lamp-* |
| σ = line_search(f, proj_z, z, dz, 10000) | a fixed step, max_step 1 | quadratic-with-limits, lamp-* |
| z = proj_z(z + σ dz) | no projection | quadratic-with-limits, lamp-unreachable |
| z left unchanged, a new array returned | z updated in place | every case |
| stop when dz is all zero or σ = 0 | (going on changes nothing: see the equivalent mutants in tests/grader/test_grading_cases_catch_mutants.py) | already-at-the-minimum, lamp-unreachable |
"""
import numpy as np

from autograder import reference
from autograder.reference._served_jacobian import (
    end_effectors_objective_and_gradient as served_energy)
from kinlib.checked_array import checked_array
from kinlib.toy_energies import Box, Quadratic

from .common import Case, Reply, angle_label, bundled, first_difference, posed, random_pose, scale_of

# The rule: autograder/grader/cases/common.py, "tolerances"; s is the largest angle of
# the expected z. Both sides take the same steps (the line search and the
# gradient are the grader's), so the path agrees to rounding; 1e-9 · s degrees.
RELATIVE_TOLERANCE = {"z": 1e-9}


def path_check(f, proj_z, z0, expected):
    tolerance = RELATIVE_TOLERANCE["z"] * scale_of(expected)

    def check(reply: Reply, case):
        if reply.error:
            return False, reply.error
        z, problem = checked_array(reply.value, expected.shape)
        if z is None:
            return False, problem
        if reply.inputs_changed:
            return False, "the starting vector z was changed (return a new array)"
        if reply.shares_input:
            return False, "returned the starting array itself (or a view of it), not a new array"
        if not np.array_equal(proj_z(z), z):
            return False, "the result lies outside the joint limits"
        if f(z) > f(z0):
            return False, f"f rose from {f(z0):.12g} to {f(z):.12g}"
        if np.max(np.abs(z - expected), initial=0.0) > tolerance:
            return False, ("not the path the spec fixes (max_iters steps of "
                           "z = proj(z + σ·(−grad)), σ from line_search(f, proj_z, z, dz, 10000)): "
                           + first_difference(expected, z, tolerance, angle_label))
        return True, f"same result as the reference after {case.args[3]} iterations"
    return check


def _case(name, f, grad_f, proj_z, max_iters, z0, note, visible=True):
    z0 = np.asarray(z0, dtype=float)
    expected = reference.projected_gradient_descent(f, grad_f, proj_z, max_iters, z0)
    return Case(id=f"projected_gradient_descent/{name}", function="projected_gradient_descent",
                args=(f, grad_f, proj_z, int(max_iters), z0), note=note, visible=visible,
                check=path_check(f, proj_z, z0, expected), ask_shares_input=True)


def _ik(rng, rig, offset=0.0):
    b = rig.ik_constraints
    target = reference.transformed_tips(posed(rig.skeleton, random_pose(rng, rig.skeleton)), b) + offset
    # The reference's energy; its grad_f's Jacobian the grader's faster one, bit for bit.
    return served_energy(rig.skeleton, b, target)


def cases(rng):
    a = np.array([3.0, -1.0, 2.0])
    weights = np.array([1.0, 10.0, 0.1])
    f = Quadratic(a, weights)
    grad_f = f.gradient
    limits = Box([-1, -5, -5], [1, 5, 5])
    lamp, hand = bundled("desk-lamp"), bundled("hand")
    lamp_ik, hand_ik = _ik(rng, lamp), _ik(rng, hand)
    far_lamp = _ik(rng, lamp, offset=2.0)
    start = np.zeros(3 * len(lamp.skeleton))
    return [
        _case("quadratic-with-limits", f, grad_f, limits, 3, np.zeros(3),
              "a quadratic whose minimum lies outside the box"),
        _case("zero-iterations", *lamp_ik, 0, start, "max_iters = 0: z itself"),
        _case("lamp-one-iteration", *lamp_ik, 1, start, "one step on the lamp"),
        _case("lamp-five-iterations", *lamp_ik, 5, start, "five steps on the lamp"),
        _case("lamp-unreachable", *far_lamp, 8, start, "a target out of reach: stops on the limits"),
        _case("already-at-the-minimum", f, grad_f, Box(-np.inf, np.inf), 4, a,
              "zero gradient: nothing changes"),
        _case("hand-ten-iterations", *hand_ik, 10, np.zeros(3 * len(hand.skeleton)),
              "five fingertips, ten steps", visible=False),
    ]
