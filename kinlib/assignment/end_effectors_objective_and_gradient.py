from ._not_written import not_written


def end_effectors_objective_and_gradient(skeleton, b, xb0):
    """The IK energy, its gradient and the joint-limit projection.

    Parameters
    ----------
    skeleton : list of m Bone
        Rest frames, lengths and limits are used; the bones' own ``xzx`` are not.
    b : (k,) array_like of int
        The constrained bones (end effectors); their tips should reach the targets.
    xb0 : (3k,) array_like of float
        Targets ``[q0x, q0y, q0z, q1x, ...]``, one per bone of ``b``.

    Returns
    -------
    f : callable, ``f(A) -> float``
        ``E(A) = Σ_j ||x_{b_j}(A) - q_j||²``, where ``x(A)`` are the tips
        (``transformed_tips``) of the skeleton posed at ``A`` (``(3m,)``, degrees).
    grad_f : callable, ``grad_f(A) -> (3m,) float ndarray``
        ``2 J(A)^T (x(A) - xb0)`` with ``J = kinematics_jacobian`` at ``A``
        (per degree).
    proj_z : callable, ``proj_z(A) -> (3m,) float ndarray``
        ``A`` clamped entry by entry to ``[xzx_min, xzx_max]`` of its bone;
        a new array, ``A`` itself is left untouched.

    None of the three changes ``skeleton``.
    """
    not_written("end_effectors_objective_and_gradient")
