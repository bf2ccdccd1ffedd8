"""Vectorised kinematics for benchmarks: forward kinematics over many poses
at once, and linear blend skinning with a few influences per vertex.

Same conventions and results (to rounding) as ``autograder.reference``;
only the loops are different: numpy runs over the poses (or vertices), the
Python loop only over the tree's levels (FK) or blocks of vertices (skinning).
Sparse skinning (``SparseSkin``, ``linear_blend_skinning_sparse``) runs in
scipy.sparse's C++ CSR loops, on two threads where there are two CPUs.
"""
import os
import threading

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
        ``indices[i, l]`` is the bone (row of ``T``) of vertex i's l-th
        influence, in ``[0, m)`` (negative numbers are refused, not wrapped).
    weights : (n, k) array_like of float
        Its weight; a dense ``W`` with these entries (at the bones'
        ``weight_index`` columns) and zeros elsewhere gives the same skin.

    Returns
    -------
    U : (n, 3) float ndarray, C-contiguous
        ``U[i] = Σ_l weights[i, l] (T[indices[i, l]] @ [V[i], 1])[:3]``.

    ``SparseSkin(V, indices, weights).pose(T)``, except that the caller's
    arrays are read block by block as they are (checked there), not first
    copied whole: keep a ``SparseSkin`` to skin one mesh at many poses.
    """
    T = np.asarray(T, dtype=float)
    if T.ndim != 3 or T.shape[1:] != (4, 4):
        raise ValueError(f"linear_blend_skinning_sparse: T must be (m, 4, 4), got shape {T.shape}")
    return SparseSkin(V, indices, weights, _caller="linear_blend_skinning_sparse", _streamed=True).pose(T)


try:        # the C++ loops behind scipy.sparse's CSR products, called on preallocated buffers
    from scipy.sparse import _sparsetools
except ImportError:                                     # pragma: no cover - a future scipy
    _sparsetools = None


class SparseSkin:
    """Linear blend skinning with k influences per vertex, its arrays laid out once for speed.

    ``SparseSkin(V, indices, weights).pose(T)`` equals
    ``linear_blend_skinning_sparse(V, T, indices, weights)`` (which makes one
    per call) and the reference with the matching dense ``W`` (to rounding,
    tested). The indices are stored as contiguous int32 and the weights
    contiguous, once; each pose then costs, per block of ``block`` vertices
    (small enough for the CPU cache), two sparse-matrix products in
    scipy.sparse's C++ loops and no numpy temporaries:

    1. blend: ``M = S @ rows`` with ``S`` the (block, m) CSR matrix of the
       weights (k per row) and ``rows`` (m, 12) the 3x4 parts of ``T``, so
       ``M[i]`` is vertex i's blended 3x4 matrix;
    2. move: ``u = B @ [v, 1]`` with ``B`` block-diagonal, ``M[i]`` as its
       3x4 block at vertex i (row 3i + r reads ``v[3i:3i+3]`` and the 1).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Rest positions.
    indices : (n, k) array_like of int
        Bone (row of the ``T`` given to ``pose``) of each influence, >= 0.
    weights : (n, k) array_like of float
        Their weights, used as given (no renormalisation).
    block : int
        Vertices per block.
    threads : int, optional
        Threads the blocks are split between (scipy's loops release the
        GIL); default (and at most) min(2, CPUs).
    """

    def __init__(self, V, indices, weights, block: int = 8192, threads: int | None = None,
                 _caller: str = "SparseSkin", _streamed: bool = False):
        V = np.asarray(V, dtype=float)
        indices, weights = np.asarray(indices), np.asarray(weights, dtype=float)
        if V.ndim != 2 or V.shape[1] != 3:
            raise ValueError(f"{_caller}: V must be (n, 3), got shape {V.shape}")
        if indices.ndim != 2 or indices.shape[0] != V.shape[0]:
            raise ValueError(f"{_caller}: indices must be (n, k) with n = {V.shape[0]} rows,"
                             f" got shape {indices.shape}")
        if indices.size and not np.issubdtype(indices.dtype, np.integer):
            raise ValueError(f"{_caller}: indices must be integers (bone numbers), got {indices.dtype}")
        if weights.shape != indices.shape:
            raise ValueError(f"{_caller}: weights must have the shape of indices {indices.shape},"
                             f" got shape {weights.shape}")
        if int(block) < 1:
            raise ValueError(f"{_caller}: block must be >= 1, got {block}")
        threads = _THREADS if threads is None else int(threads)
        if not 1 <= threads <= _THREADS:
            raise ValueError(f"{_caller}: threads must be in [1, {_THREADS}], got {threads}")
        self.threads = threads
        n, k = indices.shape
        self.n, self.k, self._caller, self._streamed = n, k, _caller, _streamed
        self.block = b = min(int(block), max(n, 1))
        self._build_structure()
        if _streamed:       # read (and the indices checked) block by block in pose
            self.vertices, self.indices, self.weights, self.bones_needed = V, indices, weights, 0
            return
        # One (strided) pass over the caller's indices; the checks then run on the compact copy.
        compact = np.ascontiguousarray(indices, dtype=np.int64)
        self.bones_needed = int(compact.max()) + 1 if compact.size else 0
        if compact.size and int(compact.min()) < 0:
            raise ValueError(f"{_caller}: indices must be bone numbers >= 0, got {int(compact.min())}")
        if self.bones_needed > np.iinfo(np.int32).max:
            raise ValueError(f"{_caller}: indices must be < 2**31 - 1, got {self.bones_needed - 1}")
        self.vertices = np.ascontiguousarray(V).reshape(-1)                 # (3n,)
        self.indices = compact.astype(np.int32).reshape(-1)                 # (k n,) row by row
        self.weights = np.ascontiguousarray(weights).reshape(-1)            # (k n,)

    def _build_structure(self):
        k, b = self.k, self.block
        # Block-local CSR structure, the same for every block (a shorter last
        # block uses its prefix): S has k entries a row, B 4 entries a row,
        # at columns 3i, 3i + 1, 3i + 2 and 3b (where the 1 is).
        self._s_indptr = np.arange(0, k * b + 1, max(k, 1), dtype=np.int64 if self._streamed else np.int32)
        self._b_indptr = np.arange(0, 12 * b + 1, 4, dtype=np.int32)
        columns = np.empty((b, 3, 4), dtype=np.int32)
        columns[..., :3] = 3 * np.arange(b, dtype=np.int32)[:, None, None] + np.arange(3, dtype=np.int32)
        columns[..., 3] = 3 * b
        self._b_indices = columns.reshape(-1)

    def pose(self, T) -> np.ndarray:
        """Skinned positions (n, 3), C-contiguous, for the pose transforms ``T`` (m, 4, 4)."""
        T = np.asarray(T, dtype=float)
        if T.ndim != 3 or T.shape[1:] != (4, 4):
            raise ValueError(f"SparseSkin.pose: T must be (m, 4, 4), got shape {T.shape}")
        if len(T) < self.bones_needed:
            raise ValueError(f"SparseSkin.pose: T must have a transform for every bone in indices,"
                             f" >= {self.bones_needed}, got {len(T)}")
        n, k, b = self.n, self.k, self.block
        U = np.zeros((n, 3))
        if n == 0 or k == 0:
            return U
        rows = np.ascontiguousarray(T[:, :3, :]).reshape(-1)               # (12 m,): rows[12 j + 4 r + c]
        starts = range(0, n, b)
        threads = min(self.threads, len(starts))
        if threads == 1:
            self._blocks(iter(starts), rows, len(T), U.reshape(-1))
        else:   # scipy's C++ loops let go of the GIL: the threads take the next block as they finish
            queue = _Blocks(starts)
            for done in [_pool().submit(self._blocks, queue, rows, len(T), U.reshape(-1))
                         for _ in range(threads)]:
                done.result()
        return U

    def _blocks(self, starts, rows, m, out):
        """Skin the blocks beginning at ``starts`` (an iterator) into ``out`` (3n,), zero there."""
        k, b = self.k, self.block
        M = np.empty(12 * b)                                                # blended 3x4 per vertex
        X = np.empty(3 * b + 1)                                             # [v of the block, 1]
        X[3 * b] = 1.0
        if self._streamed:
            I, Wb = np.empty((b, k), dtype=np.int64), np.empty((b, k))
        for start in starts:
            c = min(b, self.n - start)
            u = out[3 * start:3 * (start + c)]
            if self._streamed:
                _copy_rows(I[:c], self.indices[start:start + c])
                _copy_rows(Wb[:c], self.weights[start:start + c])
                X[:3 * c].reshape(c, 3)[...] = self.vertices[start:start + c]
                indices, weights = I[:c].reshape(-1), Wb[:c].reshape(-1)
                if indices.view(np.uint64).max() >= m:                      # negative ones too
                    self._refuse(indices, m)
            else:
                weights = self.weights[k * start:k * (start + c)]
                indices = self.indices[k * start:k * (start + c)]
                X[:3 * c] = self.vertices[3 * start:3 * (start + c)]
            if _sparsetools is not None:                                    # Y += A X, in place
                M[:12 * c] = 0
                _sparsetools.csr_matvecs(c, m, 12, self._s_indptr, indices, weights, rows, M)
                _sparsetools.csr_matvec(3 * c, 3 * b + 1, self._b_indptr, self._b_indices, M, X, u)
            else:
                u += _public_products(c, m, b, self, indices, weights, rows, X)

    def _refuse(self, indices, m):
        if indices.min() < 0:
            raise ValueError(f"{self._caller}: indices must be bone numbers >= 0, got {indices.min()}")
        raise ValueError(f"{self._caller}: indices must be bone numbers in [0, m) = [0, {m})"
                         f" (T has {m} transforms), got {indices.max()}")


def _copy_rows(target, source):
    """``target[...] = source`` for (c, k) arrays, a column at a time if ``source``'s rows are apart.

    (numpy copies a strided (c, 4) array row by row, four numbers a call.)
    """
    if source.flags.c_contiguous:
        np.copyto(target, source, casting="unsafe")
    else:
        for column in range(source.shape[1]):
            np.copyto(target[:, column], source[:, column], casting="unsafe")


class _Blocks:
    """The blocks' first vertices, handed out one at a time to whichever thread asks."""

    def __init__(self, starts):
        self._starts, self._lock = iter(starts), threading.Lock()

    def __iter__(self):
        return self

    def __next__(self):
        with self._lock:
            return next(self._starts)


_POOL, _POOL_LOCK = None, threading.Lock()


def _pool():
    """One small thread pool for SparseSkin, made when first needed."""
    global _POOL
    with _POOL_LOCK:
        if _POOL is None:
            from concurrent.futures import ThreadPoolExecutor
            _POOL = ThreadPoolExecutor(max_workers=_THREADS, thread_name_prefix="SparseSkin")
    return _POOL


_THREADS = max(1, min(2, os.cpu_count() or 1))


def _public_products(c, m, b, skin, indices, weights, rows, X):
    """``SparseSkin.pose``'s two products for one block of ``c`` vertices with the public API."""
    from scipy.sparse import csr_array
    S = csr_array((weights, indices, skin._s_indptr[:c + 1]), shape=(c, m))
    M = S @ rows.reshape(m, 12)
    B = csr_array((M.reshape(-1), skin._b_indices[:12 * c], skin._b_indptr[:3 * c + 1]),
                  shape=(3 * c, 3 * b + 1))
    return B @ X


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
