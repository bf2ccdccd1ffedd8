from ._not_written import not_written


def copy_skeleton_at(skeleton, A):
    """A copy of a skeleton posed at the angles ``A``.

    Parameters
    ----------
    skeleton : list of m Bone
    A : (3m,) array_like of float
        Angles in degrees, ``[θ11, θ12, θ13, θ21, ...]``: bone ``i`` gets
        ``A[3i:3i+3]`` as its ``xzx``.

    Returns
    -------
    list of m Bone
        New bones, equal to the input's except for ``xzx``. Neither
        ``skeleton`` nor ``A`` is changed, and no array is shared with them.

    Raises
    ------
    ValueError
        If ``A`` does not have ``3m`` entries.
    """
    not_written("copy_skeleton_at")
