"""The meshes and skinning weights of the project's rigs: closed parts and their weights.

Each rig's mesh (``data/generate_rigs.py``) is a union of closed *parts*:
capsules, discs, a lamp shade and an ellipsoid, all surfaces of revolution
built in a bone's canonical frame (its x-axis the axis of revolution) and
moved to the rest pose with that bone's ``rest_T``. ``assemble`` joins them
into ``V, F`` and computes the weights ``W``: a vertex's weight falls off
smoothly with how much farther a bone is than the nearest one
(``part_weights``), among the bones its part lists.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


# ---- meshes: closed surfaces of revolution -------------------------------------

@dataclass
class Part:
    """A closed piece of a rig's mesh and the bones that may move it.

    Attributes
    ----------
    vertices : (n, 3) float array
        Rest positions.
    faces : (f, 3) int array
        Triangles, outward-facing (counter-clockwise seen from outside).
    bones : tuple of int
        The bones that get weights on this part.
    blend_width : float
        How much farther than the nearest bone a bone may be and still get
        weight on a vertex (see ``part_weights``); wider blends bend softer.
        It does not matter for a part with a single bone.
    """

    vertices: np.ndarray
    faces: np.ndarray
    bones: tuple
    blend_width: float = 0.01


def revolve(axial, radial, segments):
    """A closed triangle mesh: a profile curve rotated about the x-axis.

    Parameters
    ----------
    axial, radial : (p,) arrays
        The profile: points ``(x, r)`` going from one pole to the other, with
        the inside of the solid on the right-hand side when walking along it
        in the (x, r) half-plane (e.g. increasing x along the outside). The
        first and last points lie on the axis (``r = 0``) and become the two
        poles; the others have ``r > 0`` and become rings.
    segments : int
        Number of vertices on each ring.

    Returns
    -------
    V : (2 + (p - 2) * segments, 3) float array
    F : (2 * (p - 2) * segments, 3) int array
        A closed, consistently oriented mesh with outward normals.
    """
    angle = 2 * np.pi * np.arange(segments) / segments
    ring_x, ring_r = np.asarray(axial[1:-1], float), np.asarray(radial[1:-1], float)
    rings = np.stack([np.repeat(ring_x, segments),
                      np.outer(ring_r, np.cos(angle)).ravel(),
                      np.outer(ring_r, np.sin(angle)).ravel()], axis=1)
    first_pole, last_pole = 0, 1 + len(rings)
    V = np.vstack([[axial[0], 0.0, 0.0], rings, [axial[-1], 0.0, 0.0]])

    around = np.arange(segments)
    following = (around + 1) % segments

    def ring(k, which):  # vertex indices of ring k (0-based) at the given angles
        return 1 + k * segments + which

    faces = [np.stack([np.full(segments, first_pole), ring(0, following), ring(0, around)], 1)]
    for k in range(len(ring_x) - 1):
        a, b = ring(k, around), ring(k, following)
        c, d = ring(k + 1, following), ring(k + 1, around)
        faces += [np.stack([a, b, c], 1), np.stack([a, c, d], 1)]
    last = len(ring_x) - 1
    faces.append(np.stack([ring(last, around), ring(last, following),
                           np.full(segments, last_pole)], 1))
    return V, np.vstack(faces)


def capsule_profile(start, end, start_radius, end_radius, spacing, cap_rings):
    """Profile of a tapered capsule: a cone from x = start to x = end, rounded
    at both ends by half-spheres of the radius there.

    ``spacing`` is the largest distance between rings along the cone;
    ``cap_rings`` the number of rings on each half-sphere (pole excluded).
    """
    cap_angle = (np.pi / 2) * np.arange(1, cap_rings + 1) / cap_rings  # pole to equator
    body_rings = max(1, math.ceil((end - start) / spacing))
    s = np.arange(1, body_rings) / body_rings
    axial = np.concatenate([[start - start_radius],
                            start - start_radius * np.cos(cap_angle),
                            start + (end - start) * s,
                            end + end_radius * np.cos(cap_angle[::-1]),
                            [end + end_radius]])
    radial = np.concatenate([[0.0],
                             start_radius * np.sin(cap_angle),
                             start_radius + (end_radius - start_radius) * s,
                             end_radius * np.sin(cap_angle[::-1]),
                             [0.0]])
    return axial, radial


def polyline_profile(corners, spacing):
    """Profile through ``corners`` ``[(x, r), ...]``, pole to pole, with
    extra points so that no two neighbours are more than ``spacing`` apart."""
    corners = np.asarray(corners, dtype=float)
    points = [corners[0]]
    for here, there in zip(corners[:-1], corners[1:]):
        pieces = max(1, math.ceil(np.sqrt(np.sum((there - here) ** 2)) / spacing))
        for s in np.arange(1, pieces + 1) / pieces:
            points.append(here + s * (there - here))
    points = np.array(points)
    return points[:, 0], points[:, 1]


def to_rest(points, rest_T):
    """Points given in a bone's canonical frame, moved to the rest pose."""
    return points @ rest_T[:3, :3].T + rest_T[:3, 3]


def capsule(bone, start, end, start_radius, end_radius, spacing, segments=24,
            cap_rings=8, flatten=1.0):
    """A tapered capsule around the canonical x-axis of ``bone``, from
    ``x = start`` to ``x = end``; ``flatten`` scales its canonical y."""
    V, F = revolve(*capsule_profile(start, end, start_radius, end_radius, spacing,
                                    cap_rings), segments)
    V[:, 1] *= flatten
    return to_rest(V, bone.rest_T), F


def disc(bone, start, end, radius, spacing, segments=32):
    """A flat cylinder around the canonical x-axis of ``bone``, from
    ``x = start`` to ``x = end``."""
    corners = [(start, 0), (start, radius), (end, radius), (end, 0)]
    V, F = revolve(*polyline_profile(corners, spacing), segments)
    return to_rest(V, bone.rest_T), F


def shade(bone, start, end, top_radius, rim_radius, spacing, segments=32):
    """A solid lamp shade (a truncated cone) around the canonical x-axis of
    ``bone``: narrow at ``x = start``, wide open at ``x = end``."""
    corners = [(start, 0), (start, top_radius), (end, rim_radius), (end, 0)]
    V, F = revolve(*polyline_profile(corners, spacing), segments)
    return to_rest(V, bone.rest_T), F


def ellipsoid(center, semi_axes, rings, segments):
    """An axis-aligned ellipsoid (the unit sphere, scaled and moved)."""
    angle = np.pi * np.arange(rings + 1) / rings
    V, F = revolve(-np.cos(angle), np.sin(angle), segments)
    return V * semi_axes + center, F


# ---- skinning weights -----------------------------------------------------------

# Vertices are rounded to this many decimals (a nanometre, the rigs being in
# metres), so that the files do not depend on the last bit that this
# machine's sin, cos and matrix product happen to give.
DECIMALS = 9


def distances_to_bone(points, bone):
    """Distance from each of ``points`` (n, 3) to the rest segment tail-tip of ``bone``."""
    tail, axis = bone.rest_T[:3, 3], bone.rest_T[:3, 0]
    along = np.clip(np.sum((points - tail) * axis, axis=1), 0.0, bone.length)
    nearest = tail + along[:, None] * axis
    return np.sqrt(np.sum((points - nearest) ** 2, axis=1))


def falloff(x):
    """Smooth step down: 1 at ``x <= 0``, 0 at ``x >= 1``, ``1 - 3x² + 2x³`` between.

    Its slope is 0 at both ends, so weights built from it have no kinks.
    """
    x = np.clip(x, 0.0, 1.0)
    return 1.0 - 3.0 * x**2 + 2.0 * x**3


def part_weights(points, skeleton, bones, blend_width):
    """Skinning weights of the vertices of one part.

    Let ``d_j`` be the distance from a vertex to bone ``j`` and ``d_near``
    the smallest of them over ``bones``. Bone ``j`` gets the raw weight
    ``falloff((d_j - d_near) / blend_width)``: 1 for the nearest bone,
    fading to 0 for bones more than ``blend_width`` farther away. Near a
    joint two bones are about equally far and share the vertex; in the
    middle of a bone only that bone moves it. The raw weights are divided by
    their sum, so each row sums to 1. Both distances change continuously over
    the mesh, so the weights do too.

    Returns
    -------
    W : (n, len(skeleton)) float array
        Zero outside the columns of ``bones``.
    """
    distances = np.stack([distances_to_bone(points, skeleton[j]) for j in bones], axis=1)
    nearest = np.min(distances, axis=1, keepdims=True)
    raw = falloff((distances - nearest) / blend_width)
    W = np.zeros((len(points), len(skeleton)))
    W[:, [skeleton[j].weight_index for j in bones]] = raw / np.sum(raw, axis=1, keepdims=True)
    return W


def assemble(parts, skeleton):
    """Join the parts into one mesh ``V, F`` and compute its weights ``W``."""
    V, F, W = [], [], []
    offset = 0
    for part in parts:
        vertices = np.round(part.vertices, DECIMALS)
        V.append(vertices)
        F.append(part.faces + offset)
        W.append(part_weights(vertices, skeleton, part.bones, part.blend_width))
        offset += len(vertices)
    return np.vstack(V), np.vstack(F), np.vstack(W)
