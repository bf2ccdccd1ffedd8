"""Cases for linear_blend_skinning: weight columns, unweighted bones, unnormalised weights.

Branches of the spec (kinlib/assignment/linear_blend_skinning.py), the wrong
neighbour most likely next to each, and the case that separates them:

| branch | plausible wrong neighbour | separated by |
|---|---|---|
| U[i] = Σ_j W[i, weight_index_j] (T[j] [V[i], 1])[:3] | T transposed, the translation left out | *-random-pose |
| column weight_index_j, not j | W[:, j] (the bone's own index) | shuffled-weight-columns, course-ikea-lamp-random-pose |
| weight_index -1: the bone takes no part | -1 read as the last column | shuffled-weight-columns |
| their T is not read (may be NaN) | 0 · T summed anyway (0 · NaN = NaN) | unweighted-bones-are-not-read |
| column 0 is a column like the others | ``weight_index > 0`` (column 0 skipped) | all-weight-on-column-0, *-random-pose |
| weights as given | rows renormalised to sum 1 | weights-used-as-given |
| bones sharing a column both contribute | one bone per column (looping over W's columns) | two-bones-share-a-column |
"""
import numpy as np

from autograder import reference
from kinlib.random_skeleton import random_skeleton

from .common import (Case, bundled, close_to, course, course_rng, first_wrong_vertex, posed, random_pose,
                     scale_of)
from .mistakes import linear_blend_skinning_mistakes

# The rule: autograder/grader/cases/common.py, "tolerances"; s is the skinned vertices' scale.
RELATIVE_TOLERANCE = {"U": 1e-9}   # sums of a few products of size s: rounding ~1e-15 s


def _label(index):
    return f"vertex {int(index[0])}, {'xyz'[int(index[1])]}"


def _case(name, V, skeleton, T, W, note, visible=True):
    expected = reference.linear_blend_skinning(V, skeleton, T, W)
    return Case(id=f"linear_blend_skinning/{name}", function="linear_blend_skinning",
                args=(V, skeleton, T, W), note=note, visible=visible,
                check=close_to(expected, RELATIVE_TOLERANCE["U"] * scale_of(expected), _label,
                               mistakes=linear_blend_skinning_mistakes, where=first_wrong_vertex(skeleton, W)))


def _posed_rig(rng, rig, stride=1):
    skeleton = posed(rig.skeleton, random_pose(rng, rig.skeleton))
    return rig.V[::stride], skeleton, reference.forward_kinematics(skeleton), rig.W[::stride]


def cases(rng):
    result = []
    for name in ("robot-arm", "hand", "tentacle"):
        rig = bundled(name)
        result.append(_case(f"{name}-random-pose", *_posed_rig(rng, rig, stride=3),
                            f"every third vertex of the {name}, posed at random"))
    lamp = course("ikea-lamp")
    if lamp is not None:  # its root has weight column 4: columns are not bone indices
        result.append(_case("course-ikea-lamp-random-pose", *_posed_rig(course_rng(rng), lamp, stride=10),
                            "the course lamp, whose root uses weight column 4", visible=False))

    # A random forest whose weight columns are a permutation, some bones unweighted.
    skeleton = random_skeleton(rng, 8, shuffle=True, weighted_probability=0.7)
    skeleton = posed(skeleton, random_pose(rng, skeleton))
    columns = max(b.weight_index for b in skeleton) + 1
    V = rng.normal(size=(50, 3))
    W = rng.random((50, columns))
    W /= W.sum(axis=1, keepdims=True)
    T = reference.forward_kinematics(skeleton)
    result.append(_case("shuffled-weight-columns", V, skeleton, T, W,
                        "weight_index is not the bone index; some bones have none"))
    unweighted = [i for i, b in enumerate(skeleton) if b.weight_index < 0]
    T_nan = T.copy()
    T_nan[unweighted] = np.nan
    if unweighted:
        result.append(_case("unweighted-bones-are-not-read", V, skeleton, T_nan, W,
                            "transforms of bones with weight_index -1 are NaN and must not be used"))
    result.append(_case("weights-used-as-given", V, skeleton, T, 0.5 * W,
                        "rows sum to 0.5: no renormalisation"))
    sharing = [bone.copy() for bone in skeleton]
    first, second = [i for i, b in enumerate(sharing) if b.weight_index >= 0][:2]
    sharing[second].weight_index = sharing[first].weight_index
    result.append(_case("two-bones-share-a-column", V, sharing, T, W,
                        f"bones {first} and {second} both use weight column "
                        f"{sharing[first].weight_index}: both contribute"))
    one_hot = np.zeros_like(W)
    one_hot[:, 0] = 1.0
    result.append(_case("all-weight-on-column-0", V, skeleton, T, one_hot,
                        "every vertex follows the bone with weight column 0", visible=False))
    return result
