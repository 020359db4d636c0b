"""One Gauss-Newton iteration of the arm IK as a bounded QP (numba; called by ``solver.robot.ik``).

The decision variable is the tick's joint step ``x = q_new - q_prev`` (rad). Linearised at the
current iterate ``q_k = q_prev + x_k`` the cost is

    |Jw (x - x_k) - ew|^2                tool pose error, rows weighted [w_pos * m; w_rot * rad]
  + mu |x - x_k|^2                       damping: Levenberg-Marquardt (|ew|^2) + singularity term
  + w_vel |x|^2                          stay near the previous solution (joint velocity)
  + w_acc |x - x_prev_tick|^2            joint acceleration (change of the last tick's step)
  + w_post |N (x - (q_rest - q_prev))|^2 posture, in the null space N of the weighted task Jacobian

subject to hard box bounds lo <= x <= hi (joint position limits and the tick's velocity bound)
and, per capsule pair closer than the activation distance, the linearised clearance
``d + g^T (x - x_k) >= min(margin, d)`` (never closer than the margin; never closer at all once
inside it). ``x = x_k`` satisfies every row, so the active-set QP starts feasible.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from solver.robot.qp import solve_qp_active_set
from solver.robot.self_collision import segment_distance

# layout of the ``params`` array
P_W_POS = 0
P_W_ROT = 1
P_W_VEL = 2
P_W_ACC = 3
P_W_POST = 4
P_DAMP_MIN = 5
P_DAMP_ERR = 6
P_DAMP_SING = 7
P_MANIP_THRESHOLD = 8
P_MARGIN = 9
P_ACTIVATION = 10
P_MAX_TASK_STEP = 11
P_FOREARM_R = 12
P_HAND_R = 13
P_QP_ITER = 14
P_CONV_POS = 15
P_CONV_ROT = 16
N_PARAMS = 17

# layout of the ``info`` array
I_POS_ERR = 0
I_ROT_ERR = 1
I_MANIP = 2
I_CLEARANCE = 3
I_QP_ITER = 4
I_BOUND_ACTIVE = 5
I_COLLISION_ACTIVE = 6
N_INFO = 7

FOREARM_LAST_JOINT = 3  # REP: the forearm capsule is fixed in the REP link
HAND_LAST_JOINT = 5  # RWP: the hand capsule lies on RWR's axis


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
def _add_clearance_rows(a, b, radius, last_joint, obstacles, J_world, x_k, params, A, bvec, m, info):
    """Append the clearance rows of one arm capsule; returns the new row count."""
    c1 = np.empty(3)
    c2 = np.empty(3)
    margin = params[P_MARGIN]
    for j in range(obstacles.shape[0]):
        dist = segment_distance(a, b, obstacles[j, 0:3], obstacles[j, 3:6], c1, c2)
        d = dist - radius - obstacles[j, 6]
        if d < info[I_CLEARANCE]:
            info[I_CLEARANCE] = d
        if d >= params[P_ACTIVATION]:
            continue
        nvec = np.empty(3)
        if dist > 1e-9:
            for k in range(3):
                nvec[k] = (c1[k] - c2[k]) / dist
        else:  # segments cross: push away from the obstacle's midpoint, else forward
            norm = 0.0
            for k in range(3):
                nvec[k] = c1[k] - 0.5 * (obstacles[j, k] + obstacles[j, 3 + k])
                norm += nvec[k] * nvec[k]
            norm = np.sqrt(norm)
            if norm > 1e-9:
                for k in range(3):
                    nvec[k] /= norm
            else:
                nvec[0] = 1.0
                nvec[1] = 0.0
                nvec[2] = 0.0
        gx = 0.0
        for s in range(7):
            g = 0.0
            if s <= last_joint:
                wx = J_world[3, s]
                wy = J_world[4, s]
                wz = J_world[5, s]
                # velocity of the point c1: v_O + w x c1 (pinocchio WORLD convention)
                vx = J_world[0, s] + wy * c1[2] - wz * c1[1]
                vy = J_world[1, s] + wz * c1[0] - wx * c1[2]
                vz = J_world[2, s] + wx * c1[1] - wy * c1[0]
                g = nvec[0] * vx + nvec[1] * vy + nvec[2] * vz
            A[m, s] = g
            gx += g * x_k[s]
        bvec[m] = min(margin, d) - d + gx
        m += 1
    return m


@njit(cache=True)
def ik_iteration(
    J_tool, J_world, p_tool, R_tool, p_rep, p_rwp, target_p, target_R,
    x_k, x_prev_tick, posture_offset, lo, hi, obstacles, params, do_step, out_x, active, info,
):
    """Errors at ``q_k = q_prev + x_k`` into ``info``; with ``do_step`` the next step into ``out_x``.

    ``posture_offset`` = q_rest - q_prev; ``lo``/``hi`` bound the step (rad). Returns the QP's
    iteration count (negative if capped), 0 without a step (asked for none, or already converged:
    position and rotation errors within ``params[P_CONV_POS]``, ``params[P_CONV_ROT]``).
    """
    n = 7
    w_pos = params[P_W_POS]
    w_rot = params[P_W_ROT]
    # --- tool pose error (world frame) ---
    e = np.empty(6)
    for k in range(3):
        e[k] = target_p[k] - p_tool[k]
    rel = target_R @ R_tool.T
    rot = np.empty(3)
    rot_err = log3(rel, rot)
    e[3] = rot[0]
    e[4] = rot[1]
    e[5] = rot[2]
    info[I_POS_ERR] = np.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
    info[I_ROT_ERR] = rot_err
    # --- manipulability (Yoshikawa) of the unweighted tool Jacobian ---
    JJt = J_tool @ J_tool.T
    det = np.linalg.det(JJt)
    manip = np.sqrt(det) if det > 0.0 else 0.0
    info[I_MANIP] = manip
    # --- clearance (always measured, rows only when stepping) ---
    info[I_CLEARANCE] = np.inf
    n_obs = obstacles.shape[0]
    max_rows = 2 * n + 2 * n_obs
    A = np.zeros((max_rows, n))
    bvec = np.zeros(max_rows)
    m = 0
    for s in range(n):
        A[m, s] = 1.0
        bvec[m] = lo[s]
        m += 1
        A[m, s] = -1.0
        bvec[m] = -hi[s]
        m += 1
    m = _add_clearance_rows(p_rep, p_rwp, params[P_FOREARM_R], FOREARM_LAST_JOINT, obstacles, J_world, x_k, params, A, bvec, m, info)
    m = _add_clearance_rows(p_rwp, p_tool, params[P_HAND_R], HAND_LAST_JOINT, obstacles, J_world, x_k, params, A, bvec, m, info)
    if not do_step or (info[I_POS_ERR] <= params[P_CONV_POS] and rot_err <= params[P_CONV_ROT]):
        return 0
    info[I_BOUND_ACTIVE] = 0.0
    info[I_COLLISION_ACTIVE] = 0.0
    # --- weighted task ---
    Jw = np.empty((6, n))
    ew = np.empty(6)
    for r in range(6):
        w = w_pos if r < 3 else w_rot
        ew[r] = w * e[r]
        for s in range(n):
            Jw[r, s] = w * J_tool[r, s]
    enorm = np.sqrt(np.sum(ew * ew))
    if enorm > params[P_MAX_TASK_STEP]:
        ew *= params[P_MAX_TASK_STEP] / enorm
        enorm = params[P_MAX_TASK_STEP]
    mu = params[P_DAMP_MIN] + params[P_DAMP_ERR] * enorm * enorm
    th = params[P_MANIP_THRESHOLD]
    if manip < th:
        ratio = 1.0 - manip / th
        mu += params[P_DAMP_SING] * ratio * ratio
    # --- null-space projector of the weighted task ---
    G = Jw @ Jw.T
    for r in range(6):
        G[r, r] += mu + 1e-12
    Jpinv_T = np.linalg.solve(G, Jw)  # (6, n) = (Jw Jw^T + mu)^-1 Jw
    N = np.eye(n) - Jw.T @ Jpinv_T
    NtN = N.T @ N
    # --- QP ---
    w_vel = params[P_W_VEL]
    w_acc = params[P_W_ACC]
    w_post = params[P_W_POST]
    H = Jw.T @ Jw + w_post * NtN
    target = ew + Jw @ x_k
    c = -(Jw.T @ target) - mu * x_k - w_acc * x_prev_tick - w_post * (NtN @ posture_offset)
    diag = mu + w_vel + w_acc
    for s in range(n):
        H[s, s] += diag
    for s in range(n):
        out_x[s] = min(max(x_k[s], lo[s]), hi[s])
    iters = solve_qp_active_set(H, c, A, bvec, m, out_x, active, int(params[P_QP_ITER]))
    for s in range(n):
        out_x[s] = min(max(out_x[s], lo[s]), hi[s])
    for i in range(2 * n):
        if active[i]:
            info[I_BOUND_ACTIVE] = 1.0
    for i in range(2 * n, m):
        if active[i]:
            info[I_COLLISION_ACTIVE] = 1.0
    info[I_QP_ITER] = iters
    return iters


@njit(cache=True)
def rotation_defect(R):
    """max |R^T R - I| of a 3x3 matrix, and its determinant."""
    worst = 0.0
    for i in range(3):
        for j in range(3):
            acc = 0.0
            for k in range(3):
                acc += R[k, i] * R[k, j]
            if i == j:
                acc -= 1.0
            worst = max(worst, abs(acc))
    det = (
        R[0, 0] * (R[1, 1] * R[2, 2] - R[1, 2] * R[2, 1])
        - R[0, 1] * (R[1, 0] * R[2, 2] - R[1, 2] * R[2, 0])
        + R[0, 2] * (R[1, 0] * R[2, 1] - R[1, 1] * R[2, 0])
    )
    return worst, det
