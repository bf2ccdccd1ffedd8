"""A correct submission of the assignment functions, in plain student style.

Written independently of autograder.reference (the grader's own solution):
loops rather than vectorised code, np.linalg.inv for the inverse of rest_T,
rotation matrices built from their own cos/sin. Each function calls the
others by their global names, as a student's notebook does, so that the
grader can swap them one at a time.

It is the base of the submissions corpus (see build.py): a mutant is this
text with one bug patched in (find and replace), an alternative is this text
followed by a snippet that redefines one function in another correct way.
"""
import math

import numpy as np

from kinlib import Bone

STEP = 1e-7          # forward-difference step of the Jacobian, in degrees
HALVINGS = 64        # how many times line_search may halve the step
FIRST_STEP = 10000   # max_step of the line search in projected_gradient_descent


def euler_angles_to_transform(xzx):
    angles = [float(a) for a in np.asarray(xzx, dtype=float).reshape(3)]
    t1, t2, t3 = [math.radians(a) for a in angles]

    def rot_x(a):
        R = np.eye(3)
        R[1, 1] = math.cos(a)
        R[1, 2] = -math.sin(a)
        R[2, 1] = math.sin(a)
        R[2, 2] = math.cos(a)
        return R

    def rot_z(a):
        R = np.eye(3)
        R[0, 0] = math.cos(a)
        R[0, 1] = -math.sin(a)
        R[1, 0] = math.sin(a)
        R[1, 1] = math.cos(a)
        return R

    result = np.eye(4)
    result[0:3, 0:3] = rot_x(t3).dot(rot_z(t2)).dot(rot_x(t1))
    return result


def forward_kinematics(skeleton):
    m = len(skeleton)
    T = np.zeros((m, 4, 4))
    done = [False] * m
    # keep sweeping over the list until every bone whose parent is done is done
    remaining = m
    while remaining > 0:
        progress = False
        for i in range(m):
            if done[i]:
                continue
            bone = skeleton[i]
            p = bone.parent_index
            if p == -1:
                parent_T = np.eye(4)
            elif done[p]:
                parent_T = T[p]
            else:
                continue
            rest = bone.rest_T
            local = rest @ euler_angles_to_transform(bone.xzx) @ np.linalg.inv(rest)
            T[i] = parent_T @ local
            done[i] = True
            remaining -= 1
            progress = True
        if not progress:
            raise ValueError("forward_kinematics: the parents form a cycle")
    return T


def transformed_tips(skeleton, b):
    T = forward_kinematics(skeleton)
    indices = np.asarray(b, dtype=int).reshape(-1)
    out = np.zeros(3 * len(indices))
    for k in range(len(indices)):
        bone = skeleton[indices[k]]
        tip = np.array([bone.length, 0.0, 0.0, 1.0])
        moved = T[indices[k]] @ (bone.rest_T @ tip)
        out[3 * k:3 * k + 3] = moved[:3]
    return out


def catmull_rom_interpolation(keyframes, t):
    n = len(keyframes)
    if n == 0:
        raise ValueError("catmull_rom_interpolation: no keyframes")
    times = []
    points = []
    for key in keyframes:
        times.append(float(key[0]))
        points.append(np.array(key[1], dtype=float).reshape(3))
    for i in range(n - 1):
        if not times[i] < times[i + 1]:
            raise ValueError("catmull_rom_interpolation: times must increase strictly")
    if n == 1 or t <= times[0]:
        return points[0].copy()
    if t >= times[n - 1]:
        return points[n - 1].copy()

    # find the segment t_i <= t < t_{i+1}
    i = 0
    while not (times[i] <= t < times[i + 1]):
        i += 1

    def slope(k):
        if k == 0:
            return (points[1] - points[0]) / (times[1] - times[0])
        if k == n - 1:
            return (points[n - 1] - points[n - 2]) / (times[n - 1] - times[n - 2])
        return (points[k + 1] - points[k - 1]) / (times[k + 1] - times[k - 1])

    h = times[i + 1] - times[i]
    s = (t - times[i]) / h
    h00 = 2 * s ** 3 - 3 * s ** 2 + 1
    h10 = s ** 3 - 2 * s ** 2 + s
    h01 = -2 * s ** 3 + 3 * s ** 2
    h11 = s ** 3 - s ** 2
    return (h00 * points[i] + h10 * h * slope(i)
            + h01 * points[i + 1] + h11 * h * slope(i + 1))


def linear_blend_skinning(V, skeleton, T, W):
    V = np.asarray(V, dtype=float)
    W = np.asarray(W, dtype=float)
    n = V.shape[0]
    V_h = np.hstack([V, np.ones((n, 1))])  # homogeneous rest positions, (n, 4)
    U = np.zeros((n, 3))
    for j in range(len(skeleton)):
        column = skeleton[j].weight_index
        if column < 0:
            continue
        moved = (np.asarray(T[j], dtype=float) @ V_h.T).T  # (n, 4)
        U = U + W[:, column:column + 1] * moved[:, :3]
    return U


def copy_skeleton_at(skeleton, A):
    A = np.array(A, dtype=float).flatten()
    if len(A) != 3 * len(skeleton):
        raise ValueError(f"copy_skeleton_at: expected {3 * len(skeleton)} angles, got {len(A)}")
    new_skeleton = []
    for i, bone in enumerate(skeleton):
        new_skeleton.append(Bone(parent_index=bone.parent_index,
                                 weight_index=bone.weight_index,
                                 rest_T=bone.rest_T.copy(),
                                 length=bone.length,
                                 xzx=A[3 * i:3 * i + 3].copy(),
                                 xzx_min=bone.xzx_min.copy(),
                                 xzx_max=bone.xzx_max.copy()))
    return new_skeleton


def end_effectors_objective_and_gradient(skeleton, b, xb0):
    skeleton = copy_skeleton_at(skeleton, np.zeros(3 * len(skeleton)))  # my own copy
    b = np.asarray(b, dtype=int).reshape(-1)
    targets = np.array(xb0, dtype=float).reshape(-1)
    low = np.zeros(3 * len(skeleton))
    high = np.zeros(3 * len(skeleton))
    for i, bone in enumerate(skeleton):
        low[3 * i:3 * i + 3] = bone.xzx_min
        high[3 * i:3 * i + 3] = bone.xzx_max

    def f(A):
        x = transformed_tips(copy_skeleton_at(skeleton, A), b)
        return float(np.sum((x - targets) ** 2))

    def grad_f(A):
        posed = copy_skeleton_at(skeleton, A)
        x = transformed_tips(posed, b)
        J = kinematics_jacobian(posed, b)
        return 2.0 * (J.T @ (x - targets))

    def proj_z(A):
        A = np.array(A, dtype=float)
        return np.minimum(np.maximum(A, low), high)

    return f, grad_f, proj_z


def kinematics_jacobian(skeleton, b):
    angles = []
    for bone in skeleton:
        angles.extend(bone.xzx.tolist())
    angles = np.array(angles)
    x0 = transformed_tips(skeleton, b)
    J = np.zeros((len(x0), len(angles)))
    for j in range(len(angles)):
        bumped = angles.copy()
        bumped[j] = bumped[j] + STEP
        x1 = transformed_tips(copy_skeleton_at(skeleton, bumped), b)
        J[:, j] = (x1 - x0) / STEP
    return J


def line_search(f, proj_z, z, dz, max_step):
    f0 = f(z)
    sigma = max_step
    halvings = 0
    while halvings <= HALVINGS:
        if f(proj_z(z + sigma * dz)) < f0:
            return sigma
        sigma = sigma / 2
        halvings += 1
    return 0.0


def projected_gradient_descent(f, grad_f, proj_z, max_iters, z):
    z = np.array(z, dtype=float)  # a copy: the caller's z stays as it is
    for it in range(max_iters):
        dz = -np.array(grad_f(z), dtype=float)
        if np.all(dz == 0):
            break
        sigma = line_search(f, proj_z, z, dz, FIRST_STEP)
        if sigma == 0:
            break
        z = proj_z(z + sigma * dz)
    return z
