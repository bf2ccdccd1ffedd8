from ._not_written import not_written


def transformed_tips(skeleton, b):
    """Pose positions of the tips of some bones, stacked into one vector.

    Parameters
    ----------
    skeleton : list of m Bone
        Posed by each bone's ``xzx``; bones in any order.
    b : (k,) array_like of int
        Indices of the bones whose tips are wanted (repeats allowed).

    Returns
    -------
    (3k,) float ndarray
        ``[x0, y0, z0, x1, y1, z1, ...]`` where ``(x_j, y_j, z_j)`` is
        ``T[b_j] @ rest_T_{b_j} @ [length_{b_j}, 0, 0, 1]`` (first three
        entries) with ``T = forward_kinematics(skeleton)``.
    """
    not_written("transformed_tips")
