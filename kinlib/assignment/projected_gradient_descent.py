from ._not_written import not_written


def projected_gradient_descent(f, grad_f, proj_z, max_iters, z):
    """Minimise ``f`` within the joint limits by projected gradient descent.

    Parameters
    ----------
    f : callable, ``f(z) -> float``
    grad_f : callable, ``grad_f(z) -> (n,) ndarray``
    proj_z : callable, ``proj_z(z) -> (n,) ndarray``
        Projection onto the joint limits (returns a new array).
    max_iters : int
        Number of iterations, ``>= 0``.
    z : (n,) float array
        Starting angles, assumed within the limits; left unchanged.

    Returns
    -------
    (n,) float ndarray
        A new array: ``max_iters`` times, ``dz = -grad_f(z)``,
        ``sigma = line_search(f, proj_z, z, dz, 10000)``,
        ``z = proj_z(z + sigma * dz)``. It stops early only when nothing
        can change any more: when ``dz`` is all zero or ``sigma`` is 0.
        Never raises ``f`` and never leaves the limits (given a feasible start).
    """
    not_written("projected_gradient_descent")
