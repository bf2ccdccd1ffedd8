from ._not_written import not_written


def euler_angles_to_transform(xzx):
    """The rotation of a twist, a bend and a twist, as a 4x4 transform.

    Parameters
    ----------
    xzx : (3,) array_like of float
        Angles ``(θ1, θ2, θ3)`` in degrees.

    Returns
    -------
    (4, 4) float ndarray
        ``[[R, 0], [0 0 0, 1]]`` with ``R = Rx(θ3) @ Rz(θ2) @ Rx(θ1)``: first a
        twist by θ1 about x, then a bend by θ2 about z, then a twist by θ3
        about x. ``Rw(φ)`` is the right-handed rotation by φ degrees about
        the w-axis (see kinlib.conventions).
    """
    not_written("euler_angles_to_transform")
