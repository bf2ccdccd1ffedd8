from ._not_written import not_written

# How many times the step may be halved before line_search gives up. The
# spec allows any cap from MIN_HALVINGS to 100; the reference uses 64.
MAX_HALVINGS = 64
MIN_HALVINGS = 30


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
        The first of ``max_step, max_step/2, max_step/4, ...`` for which
        ``f(proj_z(z + sigma * dz)) < f(z)`` holds strictly, or ``0.0`` if
        none does within the cap on halvings. The cap is the solver's choice
        between 30 and 100 halvings (``MAX_HALVINGS``, 64 here): it keeps the
        search finite when ``dz`` is not a descent direction.
    """
    not_written("line_search")
