"""The conventions of this workbook, stated once.

Every function in ``kinlib`` and ``autograder`` follows these; their
docstrings point here instead of repeating them.

Frames of a bone
----------------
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

Euler angles
------------
Three angles ``xzx = (θ1, θ2, θ3)`` in **degrees**, twist-bend-twist:
``R = Rx(θ3) @ Rz(θ2) @ Rx(θ1)`` (θ1 is applied first). ``Rw(φ)`` is the
right-handed rotation by φ degrees about the w-axis.

Forward kinematics
------------------
``T_i = T_parent @ rest_T_i @ R(xzx_i) @ inv(rest_T_i)``; the parent of a
root (``parent_index == -1``) is the identity, and a root's own angles apply
like any other bone's. Bones may come in any order: a parent may follow its
child in the list.

Tips
----
The pose tip of bone ``b`` is ``T_b @ rest_T_b @ [length_b, 0, 0, 1]``.
Several tips are stacked into one flat vector ``[x0, y0, z0, x1, y1, z1, ...]``.

Skinning
--------
``u_i = Σ_j W[i, weight_index_j] · T_j @ [v_i, 1]`` over the bones with
``weight_index_j >= 0``; bones with ``weight_index == -1`` take no part.
The weights are used as given (no renormalisation).

Inverse kinematics
------------------
The unknown vector ``A`` (length ``3m``) stacks every bone's angles in bone
order: ``[θ11, θ12, θ13, θ21, ...]``. The energy is
``E(A) = Σ_k ||x_{b_k}(A) - q_k||²`` over the constrained bones ``b`` and
their targets ``q``; its gradient is ``2 J^T (x - q)`` with the kinematic
Jacobian ``J = dx/dA`` in units of length per **degree**. The projection
clamps each angle to ``[xzx_min, xzx_max]`` of its bone.

Joint limits
------------
``xzx_min`` / ``xzx_max`` are degrees; no limit is ``-inf`` / ``+inf``. In
rig files, where JSON has no infinity, the course writes ``±1e10`` for "no
limit"; ``write_rig`` writes infinite limits the same way.
"""
