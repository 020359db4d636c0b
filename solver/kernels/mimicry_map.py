"""The mimicry mapping of one hand sample to the tool's 6D point, fused into one compiled call.

With the poses captured at control start (see :mod:`solver.mimicry`) and the task's reference
orientation ``R_ref``::

    position = t0 + s C (p - p0)
    rotation vector = log(C R(q) B),   B = R0^T C^T T0 R_ref^T  (fixed between two anchors)

``C R B`` is ``(C R R0^T C^T T0) R_ref^T``: the mapped tool rotation relative to the reference, so the
result is the 6D point ``[position, log(R R_ref^T)]`` of :mod:`solver.rotations`. One call replaces
~10 small numpy operations and a pinocchio ``log3`` (~60 us of Python at 1 kHz on this machine).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from solver.kernels.so3 import log3, quat_to_matrix_into


@njit(cache=True)
def hand_to_point6(hand_p, hand_q, p0, t0, scale, C, B, out):
    """``out`` (6,) = the tool's 6D point for the hand at ``hand_p`` (m, (3,)) turned by ``hand_q`` ([x, y, z, w])."""
    R = np.empty((3, 3))
    quat_to_matrix_into(hand_q, R)
    M = np.empty((3, 3))  # C R B
    T = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            T[i, j] = R[i, 0] * B[0, j] + R[i, 1] * B[1, j] + R[i, 2] * B[2, j]
    for i in range(3):
        for j in range(3):
            M[i, j] = C[i, 0] * T[0, j] + C[i, 1] * T[1, j] + C[i, 2] * T[2, j]
    d0 = hand_p[0] - p0[0]
    d1 = hand_p[1] - p0[1]
    d2 = hand_p[2] - p0[2]
    for i in range(3):
        out[i] = t0[i] + scale * (C[i, 0] * d0 + C[i, 1] * d1 + C[i, 2] * d2)
    rot = np.empty(3)
    log3(M, rot)
    out[3] = rot[0]
    out[4] = rot[1]
    out[5] = rot[2]
