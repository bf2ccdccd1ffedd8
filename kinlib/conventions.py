"""The conventions of this workbook, stated once; every docstring points here.

One line each (the detail is under the constant of the same name below):

FRAMES         canonical: the bone on the x-axis, tail at 0, tip at (length, 0, 0);
               ``rest_T`` maps canonical -> rest, ``T`` maps rest -> pose.
EULER_ANGLES   ``xzx = (θ1, θ2, θ3)`` in degrees, ``R = Rx(θ3) @ Rz(θ2) @ Rx(θ1)``.
FORWARD_KINEMATICS
               ``T_i = T_parent @ rest_T_i @ R(xzx_i) @ inv(rest_T_i)``; a root's
               parent is the identity; bones come in any order.
TIPS           ``T_b @ rest_T_b @ [length_b, 0, 0, 1]``, stacked ``[x0, y0, z0, x1, ...]``.
SKINNING       ``u_i = Σ_j W[i, weight_index_j] · T_j @ [v_i, 1]``; ``weight_index``
               -1 takes no part; weights used as given.
INVERSE_KINEMATICS
               ``A = [θ11, θ12, θ13, θ21, ...]``, ``E = Σ_k ||x_{b_k}(A) - q_k||²``,
               gradient ``2 J^T (x - q)``, J per degree; projection clamps to limits.
JOINT_LIMITS   degrees, ``±inf`` for none (``±1e10`` in rig files).
"""

FRAMES = "canonical -> rest (rest_T) -> pose (T)"
"""The three frames of a bone.

canonical
    The bone lies on the x-axis: its *tail* at the origin ``(0, 0, 0)``, its
    *tip* at ``(length, 0, 0)``. Twisting is rotation about the x-axis,
    bending is rotation about the z-axis.
rest
    ``rest_T`` (4x4, rigid) maps the canonical bone into the undeformed
    model: its translation column is the rest tail, and
    ``rest_T @ [length, 0, 0, 1]`` is the rest tip.
pose
    ``T`` (4x4, rigid) maps any point of the rest model to where the bone
    has moved it.
"""

EULER_ANGLES = "R = Rx(θ3) @ Rz(θ2) @ Rx(θ1), degrees"
"""Euler angles: three angles ``xzx = (θ1, θ2, θ3)`` in **degrees**, twist-bend-twist.

``R = Rx(θ3) @ Rz(θ2) @ Rx(θ1)`` (θ1 is applied first). ``Rw(φ)`` is the
right-handed rotation by φ degrees about the w-axis.
"""

FORWARD_KINEMATICS = "T_i = T_parent @ rest_T_i @ R(xzx_i) @ inv(rest_T_i)"
"""Forward kinematics: ``T_i = T_parent @ rest_T_i @ R(xzx_i) @ inv(rest_T_i)``.

The parent of a root (``parent_index == -1``) is the identity, and a root's
own angles apply like any other bone's. Bones may come in any order: a parent
may follow its child in the list.
"""

TIPS = "T_b @ rest_T_b @ [length_b, 0, 0, 1], stacked [x0, y0, z0, x1, y1, z1, ...]"
"""Tips: the pose tip of bone ``b`` is ``T_b @ rest_T_b @ [length_b, 0, 0, 1]``.

Several tips are stacked into one flat vector ``[x0, y0, z0, x1, y1, z1, ...]``.
"""

SKINNING = "u_i = Σ_j W[i, weight_index_j] · T_j @ [v_i, 1]"
"""Skinning: ``u_i = Σ_j W[i, weight_index_j] · T_j @ [v_i, 1]``.

The sum runs over the bones with ``weight_index_j >= 0``; bones with
``weight_index == -1`` take no part. The weights are used as given (no
renormalisation).
"""

INVERSE_KINEMATICS = "A = [θ11, θ12, θ13, θ21, ...], E(A) = Σ_k ||x_{b_k}(A) - q_k||²"
"""Inverse kinematics: the unknown vector, the energy, its gradient, the projection.

The unknown vector ``A`` (length ``3m``) stacks every bone's angles in bone
order: ``[θ11, θ12, θ13, θ21, ...]``. The energy is
``E(A) = Σ_k ||x_{b_k}(A) - q_k||²`` over the constrained bones ``b`` and
their targets ``q``; its gradient is ``2 J^T (x - q)`` with the kinematic
Jacobian ``J = dx/dA`` in units of length per **degree**. The projection
clamps each angle to ``[xzx_min, xzx_max]`` of its bone.
"""

JOINT_LIMITS = "xzx_min / xzx_max in degrees; -inf / +inf is no limit (±1e10 in rig files)"
"""Joint limits: ``xzx_min`` / ``xzx_max`` are degrees; no limit is ``-inf`` / ``+inf``.

In rig files, where JSON has no infinity, the course writes ``±1e10`` for "no
limit"; ``write_rig`` writes infinite limits the same way.
"""
