"""Vectorised kinematics for benchmarks: forward kinematics over many poses
at once, and linear blend skinning with a few influences per vertex.

Same conventions and results (to rounding) as ``autograder.reference``;
only the loops are different: numpy runs over the poses (or vertices), the
Python loop only over the tree's levels (FK) or blocks of vertices (skinning).
"""
import numpy as np

from kinlib import topological_order


def _rotations(degrees, axis):
    """Rotations about ``axis`` ("x" or "z") by ``degrees`` (...,) -> (..., 3, 3)."""
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    (a, b), fixed = ((1, 2), 0) if axis == "x" else ((0, 1), 2)
    R = np.zeros(degrees.shape + (3, 3))
    R[..., fixed, fixed] = 1
    R[..., a, a], R[..., a, b], R[..., b, a], R[..., b, b] = c, -s, s, c
    return R


def forward_kinematics_batched(skeleton, A):
    """Pose transforms of ``skeleton`` at N poses at once.

    Parameters
    ----------
    skeleton : list of m kinlib.Bone
        Only ``parent_index`` and ``rest_T`` are used (not ``xzx``).
    A : (N, 3m) array_like of float
        One pose per row, in degrees, stacked as in ``kinlib.conventions``.

    Returns
    -------
    T : (N, m, 4, 4) float ndarray
        ``T[n]`` equals ``reference.forward_kinematics`` of the skeleton
        posed at ``A[n]``.
    """
    m = len(skeleton)
    A = np.asarray(A, dtype=float).reshape(-1, m, 3)
    # Twist-bend-twist, as euler_angles_to_transform: Rx(θ3) Rz(θ2) Rx(θ1).
    R = _rotations(A[..., 2], "x") @ _rotations(A[..., 1], "z") @ _rotations(A[..., 0], "x")
    E = np.zeros(A.shape[:2] + (4, 4))
    E[..., :3, :3], E[..., 3, 3] = R, 1
    rest = np.array([bone.rest_T for bone in skeleton])                     # (m, 4, 4)
    rest_inverse = np.zeros_like(rest)
    rest_inverse[:, :3, :3] = rest[:, :3, :3].transpose(0, 2, 1)
    rest_inverse[:, :3, 3] = -np.einsum("mji,mj->mi", rest[:, :3, :3], rest[:, :3, 3])
    rest_inverse[:, 3, 3] = 1
    local = rest @ E @ rest_inverse                                         # (N, m, 4, 4)
    T = np.empty_like(local)
    # One product per tree level: all bones at depth d at once (their parents,
    # at depth d - 1, are done). A hand of 20 bones has 5 levels.
    for level in tree_levels(skeleton):
        parents = np.array([skeleton[j].parent_index for j in level])
        if parents[0] == -1:
            T[:, level] = local[:, level]
        else:
            T[:, level] = T[:, parents] @ local[:, level]
    return T


def tree_levels(skeleton) -> list[list[int]]:
    """Bones grouped by depth: ``[roots, their children, grandchildren, ...]``."""
    depth = {}
    for j in topological_order(skeleton):
        parent = skeleton[j].parent_index
        depth[j] = 0 if parent == -1 else depth[parent] + 1
    levels = [[] for _ in range(max(depth.values(), default=-1) + 1)]
    for j, d in depth.items():
        levels[d].append(j)
    return levels


def linear_blend_skinning_sparse(V, T, indices, weights):
    """Linear blend skinning with k influences per vertex (typically k = 4).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Rest positions.
    T : (m, 4, 4) array_like of float
        Pose transforms of the bones (``forward_kinematics``).
    indices : (n, k) array_like of int
        ``indices[i, l]`` is the bone (row of ``T``) of vertex i's l-th influence.
    weights : (n, k) array_like of float
        Its weight; a dense ``W`` with these entries (at the bones'
        ``weight_index`` columns) and zeros elsewhere gives the same skin.

    Returns
    -------
    U : (n, 3) float ndarray
        ``U[i] = Σ_l weights[i, l] (T[indices[i, l]] @ [V[i], 1])[:3]``.
    """
    V = np.asarray(V, dtype=float)
    rows = np.asarray(T, dtype=float)[:, :3, :].reshape(-1, 12)            # (m, 12)
    indices, weights = np.asarray(indices), np.asarray(weights, dtype=float)
    # Blend the 3x4 matrices first (k gathers of 12 numbers per vertex), then
    # move each vertex once by its blended matrix.
    M = np.zeros((len(V), 12))
    for l in range(indices.shape[1]):
        M += weights[:, l, None] * rows[indices[:, l]]
    M = M.reshape(-1, 3, 4)
    return np.einsum("nij,nj->ni", M[:, :, :3], V) + M[:, :, 3]


class BoneMajorSkin:
    """Linear blend skinning of one mesh at many poses, its arrays laid out once for speed.

    ``BoneMajorSkin(V, skeleton, W).pose(T)`` equals
    ``reference.linear_blend_skinning(V, skeleton, T, W)`` (to rounding,
    tested). The reference reads the weights vertex by vertex; here they are
    stored bone-major, ``(bones, n)``, and the vertices as ``(3, n)``, once,
    when the skin is made. Each pose then costs one small matrix product per
    block of vertices (the blended 3x4 matrix of every vertex) and four
    multiply-adds on contiguous rows; blocks of ``block`` vertices keep the
    blended matrices in the CPU cache.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Rest positions.
    skeleton : list of m kinlib.Bone
        Only ``weight_index`` is used: bone j blends with column
        ``W[:, weight_index_j]``; bones with ``weight_index = -1`` take no part.
    W : (n, w) array_like of float
        Weights, used as given (no renormalisation).
    block : int
        Vertices per block.
    """

    def __init__(self, V, skeleton, W, block: int = 32768):
        V, W = np.asarray(V, dtype=float), np.asarray(W, dtype=float)
        if V.ndim != 2 or V.shape[1] != 3:
            raise ValueError(f"BoneMajorSkin: V must be (n, 3), got shape {V.shape}")
        if W.ndim != 2 or W.shape[0] != V.shape[0]:
            raise ValueError(f"BoneMajorSkin: W must be (n, w) with n = {V.shape[0]} rows,"
                             f" got shape {W.shape}")
        self.bones = np.array([j for j, bone in enumerate(skeleton) if bone.weight_index != -1],
                              dtype=int)
        columns = [skeleton[j].weight_index for j in self.bones]
        if columns and max(columns) >= W.shape[1]:
            raise ValueError(f"BoneMajorSkin: W has {W.shape[1]} columns but a bone has"
                             f" weight_index {max(columns)}")
        self.vertices = np.ascontiguousarray(V.T)                       # (3, n)
        self.weights = np.ascontiguousarray(W[:, columns].T)            # (bones, n)
        self.block = int(block)

    def pose(self, T) -> np.ndarray:
        """Skinned positions (n, 3) for the pose transforms ``T`` (m, 4, 4).

        The result is the transpose of a contiguous (3, n) array (use
        ``np.ascontiguousarray`` where row-major order matters).
        """
        T = np.asarray(T, dtype=float)
        # rows[4 i + k, j] = T_j[i, k]: the 3x4 part of each weighted bone, one column per bone.
        rows = T[self.bones, :3, :].reshape(len(self.bones), 12).T.copy()
        n = self.vertices.shape[1]
        U = np.empty((3, n))
        for start in range(0, n, self.block):
            part = slice(start, start + self.block)
            M = (rows @ self.weights[:, part]).reshape(3, 4, -1)         # blended 3x4 per vertex
            v, u = self.vertices[:, part], U[:, part]
            np.multiply(M[:, 0], v[0], out=u)
            u += M[:, 1] * v[1]
            u += M[:, 2] * v[2]
            u += M[:, 3]
        return U.T
