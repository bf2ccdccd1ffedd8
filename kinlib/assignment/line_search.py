from ._not_written import not_written

# How many times the step may be halved before line_search gives up.
MAX_HALVINGS = 64


def line_search(f, proj_z, z, dz, max_step):
    """Backtracking line search along a direction, with projection.

    Parameters
    ----------
    f : callable, ``f(z) -> float``
        The energy.
    proj_z : callable, ``proj_z(z) -> ndarray``
        Projection onto the joint limits (returns a new array).
    z : (n,) float array
        Current angles; left unchanged.
    dz : (n,) float array
        Search direction; left unchanged.
    max_step : float
        First step tried, ``> 0``.

    Returns
    -------
    sigma : float
        The first of ``max_step, max_step/2, max_step/4, ...`` (at most
        ``MAX_HALVINGS = 64`` halvings, so 65 tries) for which
        ``f(proj_z(z + sigma * dz)) < f(z)`` holds strictly; ``0.0`` if none does.
    """
    not_written("line_search")
