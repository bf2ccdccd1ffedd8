from ._not_written import not_written


def levenberg_marquardt_step(J, r, damping):
    """BONUS. The Levenberg-Marquardt step: ``(JᵀJ + λ I) dz = -Jᵀ r``.

    The damped step minimises ``||J dz + r||² + λ ||dz||²``: a small λ
    gives (nearly) the Gauss-Newton step, a large λ a short step along the
    steepest descent of the energy, ``dz ≈ -Jᵀr / λ``. Because ``λ > 0``
    the matrix ``JᵀJ + λI`` is always invertible, even where J is wide or
    rank deficient.

    Parameters
    ----------
    J : (p, n) float array
        The Jacobian ``dr/dz``; left unchanged.
    r : (p,) float array
        The residual at the current angles; left unchanged.
    damping : float
        λ, strictly positive and finite.

    Returns
    -------
    dz : (n,) float ndarray
        A new array, the solution of ``(JᵀJ + λ I) dz = -Jᵀ r``.

    Raises
    ------
    ValueError
        If J is not 2-D, r does not have one entry per row of J, or
        damping is not a finite number > 0 (the message names the argument).
    """
    not_written("levenberg_marquardt_step")
