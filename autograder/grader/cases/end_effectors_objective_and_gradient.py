"""Cases for end_effectors_objective_and_gradient: f, grad_f and proj_z at several points.

Branches of the spec (kinlib/assignment/end_effectors_objective_and_gradient.py),
the wrong neighbour most likely next to each, and the case that separates them:

| branch | plausible wrong neighbour | separated by |
|---|---|---|
| f = Σ_j ‖x_j(A) − q_j‖² | the norm, not squared; a mean | every case (f at each point) |
| x(A): the skeleton posed at A | the bones' own xzx (A ignored) | every case (three different A) |
| grad_f = 2 Jᵀ (x − q) | without the 2; Jᵀ x | every case (grad_f at each point) |
| several effectors stacked | the first effector only | hand-five-fingertips, random-forest |
| proj_z clamps to [xzx_min, xzx_max] | the identity | the third point of every case (±400°, far outside) |
| proj_z returns a new array | clamps A in place | every case (A is checked after each call) |
| the skeleton is not changed | f or grad_f posing the skeleton in place | every case |

The function returns three callables; the child evaluates them at the
case's points and the grader compares with the reference's.
"""
import numpy as np

from autograder import reference
from kinlib.checked_array import checked_array
from kinlib.random_skeleton import random_skeleton

from .common import (Case, Reply, angle_label, bundled, course, course_rng,
                     first_difference, posed, random_pose)

# The rule: autograder/grader/cases/common.py, "tolerances"; one value for each of the
# three callables. s is the largest tip or target coordinate.
# f: a sum of squares of positions of size s, computed from the reference
# tips: 1e-12 * s² (relative rounding). grad_f: both sides use forward
# differences with h = 1e-7°, whose rounding error is ~eps * s / h ≈ 2e-9 s
# per entry, times |x - q|; 1e-6 * s * max(1, |x - q|) leaves a wide margin
# and still fails a missing factor 2 or a wrong sign. proj_z: clamping is exact.
RELATIVE_TOLERANCE = {"f": 1e-12, "grad_f": 1e-6, "proj_z": 0.0}


def probe_check(expected_f, expected_grad, expected_proj, scale, residual):
    def check(reply: Reply, case):
        if reply.error:
            return False, reply.error
        for k, want in enumerate(expected_f):
            got = reply.probe.get("f", [None] * len(expected_f))[k]
            value, problem = checked_array(got, (), f"f at point {k}")
            if value is None:
                return False, problem
            relative = RELATIVE_TOLERANCE["f"]
            if abs(value - want) > relative * scale**2 + relative * abs(want):
                return False, f"f at point {k}: expected {want:.15g}, got {float(value):.15g}"
        tolerance = RELATIVE_TOLERANCE["grad_f"] * scale * max(1.0, residual)
        for k, want in enumerate(expected_grad):
            got, problem = checked_array(reply.probe.get("grad_f", [None] * len(expected_grad))[k],
                                         want.shape, f"grad_f at point {k}")
            if got is None:
                return False, problem
            if np.max(np.abs(got - want)) > tolerance:
                return False, f"grad_f at point {k}: " + first_difference(want, got, tolerance, angle_label)
        for k, want in enumerate(expected_proj):
            got, problem = checked_array(reply.probe.get("proj_z", [None] * len(expected_proj))[k],
                                         want.shape, f"proj_z at point {k}")
            if got is None:
                return False, problem
            if not np.array_equal(got, want):
                return False, f"proj_z at point {k}: " + first_difference(want, got, 0.0, angle_label)
        mutated = reply.probe.get("mutated", [])
        if mutated:
            return False, f"{', '.join(sorted(set(mutated)))} changed the vector A it was given"
        if reply.inputs_changed or reply.inputs_changed_by_callables:
            return False, "the values are right, but the skeleton, b or xb0 was changed"
        return True, "f, grad_f and proj_z match the reference"
    return check


def _case(name, skeleton, b, target, points, note, visible=True):
    b = np.asarray(b, dtype=int)
    f, grad_f, proj_z = reference.end_effectors_objective_and_gradient(skeleton, b, target)
    tips = [reference.transformed_tips(posed(skeleton, A), b) for A in points]
    scale = max([1.0] + [float(np.max(np.abs(t))) for t in tips] + [float(np.max(np.abs(target)))])
    residual = max(float(np.max(np.abs(t - target))) for t in tips)
    return Case(
        id=f"end_effectors_objective_and_gradient/{name}",
        function="end_effectors_objective_and_gradient", args=(skeleton, b, target), note=note,
        visible=visible, probe={"names": ["f", "grad_f", "proj_z"], "points": points},
        check=probe_check([f(A) for A in points], [grad_f(A) for A in points],
                          [proj_z(A) for A in points], scale, residual))


def _points(rng, skeleton, count=2):
    """Poses within the limits and one far outside them (for proj_z)."""
    m = len(skeleton)
    return [random_pose(rng, skeleton) for _ in range(count)] + [rng.uniform(-400, 400, size=3 * m)]


def _target_near(rng, skeleton, b):
    return reference.transformed_tips(posed(skeleton, random_pose(rng, skeleton)), b)


def cases(rng):
    lamp = bundled("desk-lamp")
    hand = bundled("hand")
    result = [
        _case("lamp-head", lamp.skeleton, lamp.ik_constraints,
              _target_near(rng, lamp.skeleton, lamp.ik_constraints), _points(rng, lamp.skeleton),
              "the lamp's head towards a reachable point"),
        _case("hand-five-fingertips", hand.skeleton, hand.ik_constraints,
              _target_near(rng, hand.skeleton, hand.ik_constraints) + 0.01,
              _points(rng, hand.skeleton), "five effectors at once"),
    ]
    rig = course("ikea-lamp")
    if rig is not None:
        own = course_rng(rng)
        result.append(_case("course-ikea-lamp", rig.skeleton, rig.ik_constraints,
                            _target_near(own, rig.skeleton, rig.ik_constraints) + 0.2,
                            _points(own, rig.skeleton), "the course lamp, target out of reach",
                            visible=False))
    forest = random_skeleton(rng, 8, shuffle=True)
    b = rng.choice(8, size=3, replace=False)
    result.append(_case("random-forest", forest, b, _target_near(rng, forest, b),
                        _points(rng, forest), "a random forest, three effectors", visible=False))
    return result
