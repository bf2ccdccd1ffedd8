"""Dual-quaternion skinning (Kavan et al. 2007) beside linear blend skinning.

Each bone's rigid pose ``T_j = [R_j, t_j]`` becomes a unit dual quaternion
``q_j + ε d_j`` with ``d_j = ½ (0, t_j) q_j``. A vertex blends these with
its weights (after flipping each q_j into the hemisphere of the vertex's
strongest bone, since q and -q are the same rotation), divides by the norm
of the real part, and applies the resulting rigid motion. Unlike blending
matrices, the blend is always a rigid motion: no collapsing "candy
wrapper" when a joint twists by 180°. Weights are used as given, as in LBS.
"""
from __future__ import annotations

import numpy as np

from .quaternions import quaternion_from_matrix


def _product(a, b):
    """Quaternion products a b, rows (w, x, y, z); broadcasting over rows."""
    w1, x1, y1, z1 = np.moveaxis(a, -1, 0)
    w2, x2, y2, z2 = np.moveaxis(b, -1, 0)
    return np.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2],
                    axis=-1)


def dual_quaternions(T) -> tuple[np.ndarray, np.ndarray]:
    """(m, 4) real and (m, 4) dual parts of the rigid transforms T (m, 4, 4)."""
    real = np.array([quaternion_from_matrix(Tj) for Tj in T])
    translation = np.concatenate([np.zeros((len(T), 1)), T[:, :3, 3]], axis=1)
    return real, 0.5 * _product(translation, real)


def dual_quaternion_skinning(V, skeleton, T, W) -> np.ndarray:
    """Skinned positions (n, 3); arguments as ``linear_blend_skinning``."""
    V, T, W = np.asarray(V, float), np.asarray(T, float), np.asarray(W, float)
    bones = [j for j, bone in enumerate(skeleton) if bone.weight_index >= 0]
    weights = W[:, [skeleton[j].weight_index for j in bones]]            # (n, b)
    real, dual = dual_quaternions(T[bones])                               # (b, 4)
    pivot = real[np.argmax(weights, axis=1)]                              # (n, 4)
    signs = np.sign(pivot @ real.T)
    signs[signs == 0] = 1
    signed = weights * signs                                              # (n, b)
    q, d = signed @ real, signed @ dual                                   # (n, 4)
    norm = np.linalg.norm(q, axis=1, keepdims=True)
    q, d = q / norm, d / norm
    conjugate = q * [1, -1, -1, -1]
    translation = 2 * _product(d, conjugate)[:, 1:]
    rotated = _product(_product(q, np.concatenate([np.zeros((len(V), 1)), V], axis=1)), conjugate)
    return rotated[:, 1:] + translation


def mesh_volume(V, F) -> float:
    """Signed volume of a closed triangle mesh (positive when outward)."""
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    return float(np.sum(np.einsum("ij,ij->i", a, np.cross(b, c))) / 6)
