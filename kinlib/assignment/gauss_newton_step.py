from ._not_written import not_written


def gauss_newton_step(J, r):
    """BONUS. The Gauss-Newton step: the least-norm minimiser of ``||J dz + r||``.

    Near the current angles z the residual (tips minus targets) is
    ``r(z + dz) ≈ r + J dz``, so the energy ``||r(z + dz)||²`` is smallest,
    to first order, where ``||J dz + r||`` is. When several dz do that (more
    angles than tip coordinates, or angles that do not move the tips) the
    step is the one of smallest length ``||dz||``.

    Parameters
    ----------
    J : (p, n) float array
        The Jacobian ``dr/dz``, p = 3·(number of effectors), n = 3m angles;
        left unchanged. It may be wide (p < n), tall, or rank deficient.
    r : (p,) float array
        The residual at z; left unchanged.

    Returns
    -------
    dz : (n,) float ndarray
        A new array. Equivalently ``dz = -J⁺ r`` with the pseudo-inverse
        J⁺. The normal equations ``JᵀJ dz = -Jᵀr`` are singular whenever
        J is wide or rank deficient, so do not solve them directly.

    Raises
    ------
    ValueError
        If J is not 2-D, or r does not have one entry per row of J (the
        message names the argument).
    """
    not_written("gauss_newton_step")
