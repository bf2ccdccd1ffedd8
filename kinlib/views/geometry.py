"""Geometry for the 3D views: bone pyramids, normals, camera framing.

Only numpy here; ``rig_view`` turns these arrays into pythreejs objects.
three.js stores a 4x4 matrix column by column, so ``three_matrix`` converts.
"""
from __future__ import annotations

import numpy as np

PYRAMID_WIDTH = 0.12
"""Half-width of a bone pyramid's base, as a fraction of its length."""


def pyramid(length: float, half_width: float) -> tuple[np.ndarray, np.ndarray]:
    """A four-sided pyramid along the canonical bone (see kinlib.conventions).

    Its square base lies in the plane x = 0 around the tail, its apex is the
    tip ``(length, 0, 0)``. Each triangle has its own three corners, so the
    faces look flat under lighting.

    Returns
    -------
    positions : (18, 3) float32 ndarray
        Six triangles (four sides, two for the base), corner by corner.
    normals : (18, 3) float32 ndarray
        Each triangle's outward normal, repeated on its corners.
    """
    w = half_width
    apex = [length, 0.0, 0.0]
    base = [[0.0, -w, -w], [0.0, w, -w], [0.0, w, w], [0.0, -w, w]]
    triangles = [[base[0], base[1], apex], [base[1], base[2], apex],
                 [base[2], base[3], apex], [base[3], base[0], apex],
                 [base[0], base[3], base[2]], [base[0], base[2], base[1]]]
    positions = np.array(triangles, dtype=float)                     # (6, 3, 3)
    normals = np.cross(positions[:, 1] - positions[:, 0], positions[:, 2] - positions[:, 0])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.repeat(normals[:, None, :], 3, axis=1)
    return positions.reshape(-1, 3).astype(np.float32), normals.reshape(-1, 3).astype(np.float32)


def link_matrix(start, end) -> np.ndarray:
    """The (4, 4) matrix that takes the unit cylinder along y (from y = -1/2
    to 1/2, three.js's CylinderGeometry) to the segment from ``start`` to ``end``.

    Its y column is ``end - start`` (the cylinder's length), its x and z columns
    unit vectors perpendicular to it (the radius kept); the translation is the
    segment's midpoint. A zero-length segment gives a zero y column.
    """
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    axis = end - start
    length = np.linalg.norm(axis)
    direction = axis / length if length > 0 else np.array([0.0, 1.0, 0.0])
    helper = np.array([1.0, 0.0, 0.0]) if abs(direction[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    x = np.cross(direction, helper)
    x /= np.linalg.norm(x)
    z = np.cross(x, direction)
    M = np.eye(4)
    M[:3, 0], M[:3, 1], M[:3, 2], M[:3, 3] = x, axis, z, (start + end) / 2
    return M


def vertex_normals(U: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Unit vertex normals of a triangle mesh (area-weighted face normals).

    Parameters
    ----------
    U : (n, 3) float array
        Vertex positions.
    F : (f, 3) int array
        Triangles.

    Returns
    -------
    (n, 3) float32 ndarray
        Zero for a vertex on no (or only degenerate) triangles.
    """
    U = np.asarray(U, dtype=float)
    face_normals = np.cross(U[F[:, 1]] - U[F[:, 0]], U[F[:, 2]] - U[F[:, 0]])  # length = 2 area
    corners = F.reshape(-1)
    weights = np.repeat(face_normals, 3, axis=0)                              # one row per corner
    normals = np.stack([np.bincount(corners, weights[:, c], minlength=len(U)) for c in range(3)],
                       axis=1)
    lengths = np.linalg.norm(normals, axis=1, keepdims=True)
    return np.divide(normals, lengths, out=np.zeros_like(normals),
                     where=lengths > 0).astype(np.float32)


def bounding_sphere(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Centre of the bounding box of ``points`` (n, 3) and the radius around it."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    low, high = points.min(axis=0), points.max(axis=0)
    centre = (low + high) / 2
    radius = float(np.linalg.norm(points - centre, axis=1).max())
    return centre, max(radius, 1e-6)


def viewing_direction(points: np.ndarray) -> np.ndarray:
    """A unit direction to look at ``points`` from: front-right and a little
    above, tilted towards the axis along which the points are thinnest
    (a flat hand is seen from above, a tall arm from the side)."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    extent = points.max(axis=0) - points.min(axis=0)
    direction = np.array([0.45, 0.35, 1.0])
    direction[np.argmin(extent)] += 1.5
    return direction / np.linalg.norm(direction)


def look_at_quaternion(eye, target, up=(0.0, 1.0, 0.0)) -> tuple[float, float, float, float]:
    """The rotation of a three.js camera at ``eye`` looking at ``target``.

    A three.js camera looks down its own -z axis with +y up, so the rotation
    has columns ``x = up × z``, ``y = z × x``, ``z = (eye - target)/|…|``.

    Returns
    -------
    (x, y, z, w) : tuple of float
        The quaternion, in three.js's order.
    """
    z = np.asarray(eye, dtype=float) - np.asarray(target, dtype=float)
    z /= np.linalg.norm(z)
    x = np.cross(up, z)
    if np.linalg.norm(x) < 1e-9:        # looking straight along up: any x will do
        x = np.cross([1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 0.0, 1.0], z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return rotation_to_quaternion(np.column_stack([x, y, z]))


def rotation_to_quaternion(R: np.ndarray) -> tuple[float, float, float, float]:
    """A 3x3 rotation as a unit quaternion ``(x, y, z, w)`` (three.js order)."""
    R = np.asarray(R, dtype=float)
    trace = np.trace(R)
    if trace > 0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, s / 4]
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = [s / 4, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s, (R[2, 1] - R[1, 2]) / s]
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = [(R[0, 1] + R[1, 0]) / s, s / 4, (R[1, 2] + R[2, 1]) / s, (R[0, 2] - R[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = [(R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, s / 4, (R[1, 0] - R[0, 1]) / s]
    q = np.array(q) / np.linalg.norm(q)
    return tuple(float(c) for c in q)


def three_matrix(M: np.ndarray) -> tuple:
    """A 4x4 numpy matrix as the 16-tuple pythreejs's ``matrix`` trait takes
    (three.js stores matrices column by column)."""
    return tuple(float(c) for c in np.asarray(M, dtype=float).T.reshape(16))


def from_three_matrix(elements) -> np.ndarray:
    """The inverse of ``three_matrix``: a 16-tuple back to a 4x4 array."""
    return np.asarray(elements, dtype=float).reshape(4, 4).T


def _pivots_and_chains(skeleton):
    """For each bone: the rest pivots (tails) of the joints that can turn it, from the
    topmost down to its own, and the length of the chain of segments between them.

    A joint "can turn" unless its limits allow exactly one angle each, and that angle
    is 0 (then the bone stays as it is at rest relative to its parent, and the
    segment through that joint is rigid). A joint fixed at another angle counts as
    one that turns: the bound below then holds too, only a little looser.
    """
    tails = np.array([np.asarray(bone.rest_T, dtype=float)[:3, 3] for bone in skeleton]
                     ).reshape(-1, 3)
    turns = [bool(np.any(np.asarray(b.xzx_min, float) < np.asarray(b.xzx_max, float))
                  or np.any(np.asarray(b.xzx_min, float) != 0)) for b in skeleton]
    chains = []
    for b in range(len(skeleton)):
        pivots, turn, bone, seen = [], [], b, set()
        while bone >= 0 and bone not in seen:         # bones may come in any order
            seen.add(bone)
            if turns[bone]:
                pivots.append(tails[bone])
                turn.append(largest_turn(skeleton[bone]))
            bone = skeleton[bone].parent_index
        pivots = np.array(pivots[::-1]).reshape(-1, 3)  # topmost first
        length = float(np.linalg.norm(np.diff(pivots, axis=0), axis=1).sum()) if len(pivots) else 0.0
        chains.append((pivots, length, np.array(turn[::-1])))
    return chains


def largest_turn(bone) -> float:
    """The largest angle (radians, at most π) by which ``bone``'s joint can turn within its
    limits: ``R = Rx(θ3) Rz(θ2) Rx(θ1)`` turns by at most ``|θ1| + |θ2| + |θ3|`` (the angle
    of a product of rotations is at most the sum of their angles)."""
    low, high = np.asarray(bone.xzx_min, float), np.asarray(bone.xzx_max, float)
    largest = np.maximum(np.abs(low), np.abs(high)).sum()
    return float(min(np.radians(largest), np.pi)) if np.isfinite(largest) else float(np.pi)


def reach_radius(skeleton, points, moves, centre, weights=None) -> float:
    """The radius of a sphere round ``centre`` that holds every place each of ``points``
    can reach in any pose within the skeleton's joint limits.

    Parameters
    ----------
    skeleton : list of kinlib.Bone
    points : (n, 3) float array
        Rest positions: the skin's vertices, the bones' tails and tips.
    moves : (n, m) bool array
        ``moves[i, b]``: bone ``b`` moves point ``i`` (a row of False: it never moves).
    centre : (3,) float array
    weights : (n, m) float array, optional
        ``weights[i, b]``: how much bone ``b`` weighs on point ``i`` in linear blend
        skinning (tails and tips: 1 on their bone). Where a row is ≥ 0 and sums to 1,
        the point's bound is the weighted mean of its bones' bounds rather than the
        largest of them (see below): a vertex that a far finger bone moves by a
        hundredth of its weight no longer counts as carried by that finger.

    Returns
    -------
    float

    Why it holds (a chain of rigid segments)
    ----------------------------------------
    Posing bone ``b`` turns it about its pivot (the tail, ``rest_T_b``'s origin,
    carried by the parent): ``T_b = T_parent · rest_T_b · R · rest_T_b⁻¹``. Take the
    joints that can turn a point ``p`` rigidly attached to ``b``, with pivots
    ``j_1`` (topmost) … ``j_k`` (nearest ``p``). Nothing above ``j_1`` turns, so
    ``j_1`` never moves; between two consecutive pivots, and between ``j_k`` and ``p``,
    there are only joints that cannot turn, so each segment is rigid and keeps its
    rest length. By the triangle inequality ``|p_posed - j_1| ≤ Σ|j_{i+1} - j_i| + |p - j_k|``,
    whatever the angles: ``p`` stays in a ball round ``j_1``, and that ball in the
    sphere round ``centre`` of radius ``|j_1 - centre| + that sum``. A skin vertex
    moved by several bones (linear blend skinning, weights ≥ 0 summing to 1) is a
    convex combination of the places its bones would take it, so it stays in the
    convex hull of their balls, which the sphere holds too. (Not covered: weights
    that do not sum to 1, and dual quaternion skinning, which blends the transforms
    before it moves a vertex.) The bound ignores how far within its limits a joint
    may turn in the chain's bound; a second bound uses it: with ``G_i`` the turn about
    ``j_i`` (at most ``α_i``, ``largest_turn``), ``T_b p = G_1 ⋯ G_k p`` and, the
    ``G`` being isometries, ``|T_b p - p| ≤ Σ_i |G_i p - p| ≤ Σ_i 2 sin(α_i / 2) |p - j_i|``:
    ``p`` stays in that ball round its rest place. Each point takes the smaller of the two.
    With ``weights``: a skinned vertex is ``Σ_b w_b T_b p`` and, by the triangle inequality,
    ``|Σ_b w_b T_b p - centre| ≤ Σ_b w_b |T_b p - centre|``, each term at most bone ``b``'s
    bound for ``p``: the weighted mean of the bounds holds, and is smaller than the largest.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    centre = np.asarray(centre, dtype=float)
    chains = _pivots_and_chains(skeleton)
    radius = 0.0
    moves = np.asarray(moves, dtype=bool).reshape(len(points), len(chains))
    blended = np.zeros(len(points), dtype=bool)
    if weights is not None:
        weights = np.where(moves, np.asarray(weights, dtype=float).reshape(moves.shape), 0.0)
        blended = (weights >= 0).all(axis=1) & (np.abs(weights.sum(axis=1) - 1) <= 1e-6)
        mean = np.zeros(len(points))
    for b, (pivots, length, turn) in enumerate(chains):
        mine = np.flatnonzero(moves[:, b])
        if not len(mine):
            continue
        if not len(pivots):                 # nothing turns this bone: its points stay put
            reach = np.linalg.norm(points[mine] - centre, axis=1)
        else:
            chain = (np.linalg.norm(pivots[0] - centre) + length
                     + np.linalg.norm(points[mine] - pivots[-1], axis=1))
            to_pivots = np.linalg.norm(points[mine, None, :] - pivots[None, :, :], axis=2)
            moved = (to_pivots * (2 * np.sin(turn / 2))).sum(axis=1)
            rest = np.linalg.norm(points[mine] - centre, axis=1)
            reach = np.minimum(chain, rest + moved)
        if weights is not None:
            mean[mine] += weights[mine, b] * reach
            reach = reach[~blended[mine]]    # the others count by their mean, below
        radius = max(radius, float(reach.max(initial=0.0)))
    if blended.any():
        radius = max(radius, float(mean[blended].max()))
    still = ~moves.any(axis=1)
    if still.any():
        radius = max(radius, float(np.linalg.norm(points[still] - centre, axis=1).max()))
    return radius
