from ._not_written import not_written


def forward_kinematics(skeleton):
    """The pose transform of every bone.

    Parameters
    ----------
    skeleton : list of m Bone
        Bones in any order: a parent may come after its child. The parent
        pointers form a forest (no cycles).

    Returns
    -------
    T : (m, 4, 4) float ndarray
        ``T[i]`` maps rest positions to pose positions for bone ``i``:
        ``T[i] = T[p] @ rest_T_i @ E(xzx_i) @ inv(rest_T_i)``, where ``p`` is
        the parent of ``i``, ``E`` is ``euler_angles_to_transform``, and
        ``T[p]`` is the identity for a root. A root's own angles apply like
        any other bone's. All angles zero gives identities.
    """
    not_written("forward_kinematics")
