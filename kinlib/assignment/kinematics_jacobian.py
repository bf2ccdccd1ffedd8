from ._not_written import not_written

# Step of the forward differences, in degrees.
H = 1e-7


def kinematics_jacobian(skeleton, b):
    """Derivatives of the effector tips with respect to all angles.

    Parameters
    ----------
    skeleton : list of m Bone
        Posed at its bones' ``xzx``; left unchanged.
    b : (k,) array_like of int
        The bones whose tips are differentiated.

    Returns
    -------
    J : (3k, 3m) float ndarray
        Forward differences with step ``h = 1e-7`` degrees:
        ``J[:, j] = (x(a + h e_j) - x(a)) / h``, where ``a`` stacks the
        skeleton's angles, ``e_j`` is the j-th unit vector and ``x`` is
        ``transformed_tips(·, b)``. Units: length per degree.
        The joint limits are ignored here.
    """
    not_written("kinematics_jacobian")
