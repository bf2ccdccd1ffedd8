"""automatic_weights: skinning weights for a mesh and skeleton that have none.

"Bone heat" (Baran and Popović 2007): each bone's weight is the steady
temperature of the surface when the bone is a heat source and heat
diffuses along the mesh. On the mesh, with the cotangent Laplacian ``L``
(negative semi-definite) and the lumped mass matrix ``M``, the weights of
bone j solve

    (-L + M H) w_j = M H p_j,

where ``p_j(v) = 1`` if bone j is the bone nearest to vertex v (distance to
the bone's rest segment) and 0 otherwise, and ``H(v) = 1 / d(v)²`` with
``d(v)`` that nearest distance: a vertex close to its bone is held hard to
it, one far from every bone is left to diffusion. The weights are then
clamped at 0 and each row divided by its sum. They are smooth (a diffusion),
non-negative, and sum to one.
"""
from __future__ import annotations

import numpy as np


def cotangent_laplacian(V, F):
    """(n, n) sparse cotangent Laplacian (rows sum to 0, off-diagonal ½(cot α + cot β))."""
    from scipy import sparse

    n = len(V)
    rows, cols, values = [], [], []
    for k in range(3):   # the angle at corner k faces the edge (k+1, k+2)
        i, j, o = F[:, (k + 1) % 3], F[:, (k + 2) % 3], F[:, k]
        u, w = V[i] - V[o], V[j] - V[o]
        cot = np.einsum("ij,ij->i", u, w) / np.maximum(np.linalg.norm(np.cross(u, w), axis=1), 1e-300)
        rows += [i, j]
        cols += [j, i]
        values += [cot / 2, cot / 2]
    L = sparse.coo_matrix((np.concatenate(values), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(n, n)).tocsr()
    return L - sparse.diags(np.asarray(L.sum(axis=1)).ravel())


def lumped_mass(V, F):
    """(n, n) sparse diagonal: a third of the area of the triangles around each vertex."""
    from scipy import sparse

    areas = np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1) / 2
    mass = np.bincount(F.ravel(), weights=np.repeat(areas / 3, 3), minlength=len(V))
    return sparse.diags(np.maximum(mass, 1e-300))


def distances_to_bones(V, skeleton, bones) -> np.ndarray:
    """(n, len(bones)) distance from each vertex to each bone's rest segment (tail to tip)."""
    out = np.empty((len(V), len(bones)))
    for column, j in enumerate(bones):
        bone = skeleton[j]
        tail = bone.rest_T[:3, 3]
        axis = bone.rest_T[:3, 0] * bone.length
        s = np.clip((V - tail) @ axis / max(axis @ axis, 1e-300), 0.0, 1.0) if bone.length > 0 else 0.0
        out[:, column] = np.linalg.norm(V - tail - np.outer(s, axis), axis=1)
    return out


def automatic_weights(V, F, skeleton) -> np.ndarray:
    """(n, k) weights for the bones with ``weight_index >= 0`` (k = largest index + 1).

    Columns no bone uses stay zero. Needs scipy.
    """
    from scipy.sparse.linalg import splu

    V, F = np.asarray(V, dtype=float), np.asarray(F, dtype=int)
    bones = [j for j, bone in enumerate(skeleton) if bone.weight_index >= 0]
    if not bones:
        raise ValueError("automatic_weights: no bone has a weight_index >= 0")
    d = distances_to_bones(V, skeleton, bones)
    nearest = np.argmin(d, axis=1)
    heat = 1.0 / np.maximum(d[np.arange(len(V)), nearest], 1e-9) ** 2
    L, M = cotangent_laplacian(V, F), lumped_mass(V, F)
    from scipy import sparse
    MH = M @ sparse.diags(heat)
    solve = splu((-L + MH).tocsc()).solve
    columns = max(skeleton[j].weight_index for j in bones) + 1
    W = np.zeros((len(V), columns))
    for column, j in enumerate(bones):
        W[:, skeleton[j].weight_index] += solve(MH @ (nearest == column).astype(float))
    W = np.clip(W, 0.0, None)
    # A vertex no heat reaches (one that no triangle uses) follows its nearest bone.
    cold = W.sum(axis=1) <= 0
    W[cold, [skeleton[bones[c]].weight_index for c in nearest[cold]]] = 1.0
    return W / W.sum(axis=1, keepdims=True)
