"""Unit quaternions (w, x, y, z) for rotations: conversion and slerp.

A unit quaternion ``q = (cos φ/2, sin φ/2 · axis)`` is the rotation by φ
about ``axis``; ``q`` and ``-q`` are the same rotation.
"""
from __future__ import annotations

import numpy as np


def quaternion_from_matrix(M) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (3x3 or 4x4), w >= 0."""
    Rm = np.asarray(M, dtype=float)[:3, :3]
    w = np.sqrt(max(0.0, 1 + np.trace(Rm))) / 2
    x = np.copysign(np.sqrt(max(0.0, 1 + Rm[0, 0] - Rm[1, 1] - Rm[2, 2])) / 2, Rm[2, 1] - Rm[1, 2])
    y = np.copysign(np.sqrt(max(0.0, 1 - Rm[0, 0] + Rm[1, 1] - Rm[2, 2])) / 2, Rm[0, 2] - Rm[2, 0])
    z = np.copysign(np.sqrt(max(0.0, 1 - Rm[0, 0] - Rm[1, 1] + Rm[2, 2])) / 2, Rm[1, 0] - Rm[0, 1])
    q = np.array([w, x, y, z])
    return q / np.linalg.norm(q)


def matrix_from_quaternion(q) -> np.ndarray:
    """4x4 rotation of a unit quaternion (w, x, y, z)."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    T = np.eye(4)
    T[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                 [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                 [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]
    return T


def slerp(q0, q1, s) -> np.ndarray:
    """The unit quaternion a fraction ``s`` of the way from q0 to q1, the shorter way."""
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
    cosine = float(q0 @ q1)
    if cosine < 0:
        q1, cosine = -q1, -cosine
    if cosine > 1 - 1e-12:   # (almost) the same rotation: straight line, renormalised
        q = (1 - s) * q0 + s * q1
        return q / np.linalg.norm(q)
    angle = np.arccos(cosine)
    return (np.sin((1 - s) * angle) * q0 + np.sin(s * angle) * q1) / np.sin(angle)
