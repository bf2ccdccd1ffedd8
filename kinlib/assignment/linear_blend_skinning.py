from ._not_written import not_written


def linear_blend_skinning(V, skeleton, T, W):
    """Deform a mesh by blending its bones' pose transforms.

    Parameters
    ----------
    V : (n, 3) float array
        Rest positions of the vertices.
    skeleton : list of m Bone
        Only ``weight_index`` is used: the column of ``W`` of each bone, or
        ``-1`` for a bone that takes no part.
    T : (m, 4, 4) float array
        Pose transforms, e.g. from ``forward_kinematics``.
    W : (n, k) float array
        Weights, used as given (rows need not sum to one).

    Returns
    -------
    U : (n, 3) float ndarray
        ``U[i] = Σ_j W[i, weight_index_j] · (T[j] @ [V[i], 1])[:3]`` over the
        bones ``j`` with ``weight_index_j >= 0``. The transforms of bones with
        ``weight_index == -1`` are not needed (they may hold anything, even
        NaN); bones sharing a column of ``W`` both contribute.
    """
    not_written("linear_blend_skinning")
