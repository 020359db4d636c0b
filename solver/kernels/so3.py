"""SO(3) kernels for the control tick (numba; results into ``out`` arrays, 3x3 temporaries only):
the rotation log and exp, quaternion -> matrix, and the 6D point <-> pose maps of :mod:`solver.rotations`.

They exist beside pinocchio's ``log3`` because a compiled tick calls them without a trip through
Python (one pinocchio call from Python costs ~2-5 us; a whole fused step costs that).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def log3(R, out):
    """Rotation vector (rad) of the rotation matrix ``R`` into ``out``; returns the angle in [0, pi]."""
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    cos_a = min(max(0.5 * (tr - 1.0), -1.0), 1.0)
    angle = np.arccos(cos_a)
    vx = 0.5 * (R[2, 1] - R[1, 2])
    vy = 0.5 * (R[0, 2] - R[2, 0])
    vz = 0.5 * (R[1, 0] - R[0, 1])
    if angle < 1e-6:
        out[0] = vx
        out[1] = vy
        out[2] = vz
        return np.sqrt(vx * vx + vy * vy + vz * vz)
    if angle < np.pi - 1e-3:
        s = angle / np.sin(angle)
        out[0] = vx * s
        out[1] = vy * s
        out[2] = vz * s
        return angle
    # near pi: the axis from the symmetric part, sign from the skew part
    one_m_cos = 1.0 - cos_a
    ax = np.sqrt(max((R[0, 0] - cos_a) / one_m_cos, 0.0))
    ay = np.sqrt(max((R[1, 1] - cos_a) / one_m_cos, 0.0))
    az = np.sqrt(max((R[2, 2] - cos_a) / one_m_cos, 0.0))
    if ax >= ay and ax >= az:
        ay = np.copysign(ay, R[0, 1] + R[1, 0])
        az = np.copysign(az, R[0, 2] + R[2, 0])
        if vx < 0.0:
            ax, ay, az = -ax, -ay, -az
    elif ay >= az:
        ax = np.copysign(ax, R[0, 1] + R[1, 0])
        az = np.copysign(az, R[1, 2] + R[2, 1])
        if vy < 0.0:
            ax, ay, az = -ax, -ay, -az
    else:
        ax = np.copysign(ax, R[0, 2] + R[2, 0])
        ay = np.copysign(ay, R[1, 2] + R[2, 1])
        if vz < 0.0:
            ax, ay, az = -ax, -ay, -az
    norm = np.sqrt(ax * ax + ay * ay + az * az)
    out[0] = ax / norm * angle
    out[1] = ay / norm * angle
    out[2] = az / norm * angle
    return angle


@njit(cache=True)
def quat_to_matrix_into(q, R):
    """The rotation matrix of the quaternion ``q = [x, y, z, w]`` (normalised here) into ``R`` (3, 3)."""
    n = np.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    x = q[0] / n
    y = q[1] / n
    z = q[2] / n
    w = q[3] / n
    R[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    R[0, 1] = 2.0 * (x * y - z * w)
    R[0, 2] = 2.0 * (x * z + y * w)
    R[1, 0] = 2.0 * (x * y + z * w)
    R[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    R[1, 2] = 2.0 * (y * z - x * w)
    R[2, 0] = 2.0 * (x * z - y * w)
    R[2, 1] = 2.0 * (y * z + x * w)
    R[2, 2] = 1.0 - 2.0 * (x * x + y * y)


@njit(cache=True)
def exp3_into(r, R):
    """The rotation matrix of the rotation vector ``r`` (rad, (3,); Rodrigues) into ``R`` (3, 3)."""
    x = r[0]
    y = r[1]
    z = r[2]
    t2 = x * x + y * y + z * z
    if t2 < 1e-8:  # series: exact to ~1e-17 here, and no 0/0
        a = 1.0 - t2 / 6.0
        b = 0.5 - t2 / 24.0
    else:
        t = np.sqrt(t2)
        a = np.sin(t) / t
        b = (1.0 - np.cos(t)) / t2
    R[0, 0] = 1.0 - b * (y * y + z * z)
    R[1, 1] = 1.0 - b * (x * x + z * z)
    R[2, 2] = 1.0 - b * (x * x + y * y)
    R[0, 1] = b * x * y - a * z
    R[1, 0] = b * x * y + a * z
    R[0, 2] = b * x * z + a * y
    R[2, 0] = b * x * z - a * y
    R[1, 2] = b * y * z - a * x
    R[2, 1] = b * y * z + a * x


@njit(cache=True)
def rotation_of_point6(point6, reference, R):
    """``R`` (3, 3) = exp(r) R_ref for the 6D point ``[x, y, z, rx, ry, rz]`` (see :mod:`solver.rotations`)."""
    E = np.empty((3, 3))
    exp3_into(point6[3:6], E)
    for i in range(3):
        for j in range(3):
            R[i, j] = E[i, 0] * reference[0, j] + E[i, 1] * reference[1, j] + E[i, 2] * reference[2, j]


@njit(cache=True)
def point6_of_pose(position, rotation, reference, out):
    """``out`` (6,) = ``[position, log(R R_ref^T)]``: the 6D point of a pose (m, rad)."""
    rel = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            rel[i, j] = rotation[i, 0] * reference[j, 0] + rotation[i, 1] * reference[j, 1] + rotation[i, 2] * reference[j, 2]
    rot = np.empty(3)
    log3(rel, rot)
    for k in range(3):
        out[k] = position[k]
        out[3 + k] = rot[k]
