"""One Gauss-Newton iteration of the arm IK as a bounded QP (numba; called by ``solver.robot.ik``).

The decision variable is the tick's joint step ``x = q_new - q_prev`` (rad). Linearised at the
current iterate ``q_k = q_prev + x_k`` the cost is

    |Jw (x - x_k) - ew|^2                tool pose error, rows weighted [w_pos * m; w_rot * rad]
  + mu |x - x_k|^2                       damping: Levenberg-Marquardt (|ew|^2) + singularity term
  + w_vel |x|^2                          stay near the previous solution (joint velocity)
  + w_acc |x - x_prev_tick|^2            joint acceleration (change of the last tick's step)
  + w_post |N (x - (q_rest - q_prev))|^2 posture, in the null space N of the weighted task Jacobian
                                         (and of the clearance rows in the comfort zone it pushes into)
  + w_sp |x - x_null|^2                  the same posture wish in the full joint space, weighted only
                                         near a singularity and while the goal is missed: at the
                                         stretched elbow it keeps the arm on the posture's side of the
                                         fold, so a hand coming back in finds the bent-elbow branch
  + w_clear sum (h_i (x - x_k) - (comfort - d_i))^2  over pairs in the comfort zone, h_i the
                                         null-space part of the clearance gradient: turn away early

subject to hard box bounds lo <= x <= hi (joint position limits and the tick's velocity bound)
and, per capsule pair closer than the activation distance, the linearised clearance
``d + g^T (x - x_k) >= min(margin, d)`` (never closer than the margin; never closer at all once
inside it). ``x = x_k`` satisfies every row, so the active-set QP starts feasible.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from solver.kernels.so3 import log3
from solver.robot.qp import solve_qp_active_set
from solver.robot.small_linalg import cholesky, cholesky_solve, mat_mul_t, mat_t_mul, mat_t_vec, mat_vec
from solver.robot.self_collision import segment_distance

# layout of the ``params`` array
P_W_POS = 0
P_W_ROT = 1
P_W_VEL = 2
P_W_ACC = 3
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
P_COMFORT = 17
P_CLEAR_GAIN = 18
P_POSTURE_GAIN = 19
P_NULL_SPEED = 20
P_DT = 21  # set every tick
P_FOREARM_LAST = 22  # chain index of the joint whose link carries the forearm capsule
P_HAND_LAST = 23  # chain index of the joint whose link carries the hand capsule
P_SING_POSTURE = 24
P_SING_POSTURE_ERR = 25
P_SING_POSTURE_MANIP = 26
N_PARAMS = 27

# layout of the ``info`` array
I_POS_ERR = 0
I_ROT_ERR = 1
I_MANIP = 2
I_CLEARANCE = 3
I_QP_ITER = 4
I_BOUND_ACTIVE = 5
I_COLLISION_ACTIVE = 6
N_INFO = 7

FOREARM_LAST_JOINT = 3  # the Hubo's REP: its forearm capsule is fixed in the REP link (P_FOREARM_LAST per arm)
HAND_LAST_JOINT = 5  # the Hubo's RWP: its hand capsule lies on RWR's axis (P_HAND_LAST per arm)


@njit(cache=True)
def _add_clearance_rows(a, b, radius, last_joint, obstacles, J_world, x_k, params, A, bvec, dvals, m, info):
    """Append the clearance rows of one arm capsule (their clearance into ``dvals``); returns the row count."""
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
        for s in range(J_world.shape[1]):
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
        dvals[m] = d
        m += 1
    return m


# rows of the per-tick workspace ``W`` (9, nq), filled by ``prepare_tick``
W_Q_PREV = 0  # q_previous clipped into the limits (rad)
W_LO = 1  # lower bound of the step x (rad)
W_HI = 2  # upper bound of the step x (rad)
W_LO_ABS = 3  # lower bound of q_new (rad)
W_HI_ABS = 4  # upper bound of q_new (rad)
W_X_LAST = 5  # the last tick's step, rescaled to this dt (rad)
W_POSTURE = 6  # q_rest - q_prev (rad)
W_X = 7  # current step x_k (rad)
W_Q = 8  # current iterate q_prev + x_k (rad)
W_ROWS = 9


@njit(cache=True)
def check_inputs(target_p, target_R, q_prev, lower, upper, tol, rot_tol):
    """0 when the tick's inputs are usable; else a code for the Python side's error message.

    1: target_position not finite, 2: target_rotation not finite, 3: not a rotation (max|R^T R - I|
    above ``rot_tol`` or det <= 0),
    4: q_previous not finite, 100 + j: q_previous[j] beyond its limits by more than ``tol``.
    """
    for k in range(3):
        if not np.isfinite(target_p[k]):
            return 1
    for i in range(3):
        for j in range(3):
            if not np.isfinite(target_R[i, j]):
                return 2
    defect, det = rotation_defect(target_R)
    if defect > rot_tol or det <= 0.0:
        return 3
    for j in range(q_prev.shape[0]):
        if not np.isfinite(q_prev[j]):
            return 4
    for j in range(q_prev.shape[0]):
        if q_prev[j] < lower[j] - tol or q_prev[j] > upper[j] + tol:
            return 100 + j
    return 0


@njit(cache=True)
def prepare_tick(q_in, lower, upper, vel, dt, last_x, last_scale, posture, W):
    """Fill the workspace: clipped q_prev, step bounds (position limits and velocity*dt), the last
    tick's step scaled by ``last_scale`` (0 to forget it), the posture offset; x_k = 0."""
    for j in range(q_in.shape[0]):
        qp = min(max(q_in[j], lower[j]), upper[j])
        W[W_Q_PREV, j] = qp
        lo_abs = max(lower[j], qp - vel[j] * dt)
        hi_abs = min(upper[j], qp + vel[j] * dt)
        W[W_LO_ABS, j] = lo_abs
        W[W_HI_ABS, j] = hi_abs
        W[W_LO, j] = lo_abs - qp
        W[W_HI, j] = hi_abs - qp
        W[W_X_LAST, j] = last_x[j] * last_scale
        W[W_POSTURE, j] = posture[j] - qp
        W[W_X, j] = 0.0
        W[W_Q, j] = qp


@njit(cache=True)
def _null_projector(J, mu):
    """I - J^T (J J^T + mu I)^-1 J: the (damped) projector onto the null space of the rows of J."""
    rows = J.shape[0]
    G = mat_mul_t(J, J)
    for r in range(rows):
        G[r, r] += mu + 1e-12
    L, ok = cholesky(G)
    if not ok:  # cannot happen with mu > 0; be safe: no null space
        return np.zeros((J.shape[1], J.shape[1]))
    P = mat_t_mul(J, cholesky_solve(L, J))
    for i in range(J.shape[1]):
        for j in range(J.shape[1]):
            P[i, j] = (1.0 if i == j else 0.0) - P[i, j]
    return P


@njit(cache=True)
def _constraint_rows(J_world, p_tool, p_rep, p_rwp, W, obstacles, params, info):
    """The step's rows ``A x >= b``: the box (position limits and velocity*dt), then the clearance rows.

    Returns (A, b, clearance of each row (m; box rows 0), row count); the smallest clearance goes to info.
    """
    n = W.shape[1]
    lo = W[W_LO]
    hi = W[W_HI]
    info[I_CLEARANCE] = np.inf
    max_rows = 2 * n + 2 * obstacles.shape[0]
    A = np.zeros((max_rows, n))
    bvec = np.zeros(max_rows)
    dvals = np.zeros(max_rows)
    m = 0
    for s in range(n):
        A[m, s] = 1.0
        bvec[m] = lo[s]
        m += 1
        A[m, s] = -1.0
        bvec[m] = -hi[s]
        m += 1
    x_k = W[W_X]
    m = _add_clearance_rows(p_rep, p_rwp, params[P_FOREARM_R], int(params[P_FOREARM_LAST]), obstacles, J_world, x_k, params, A, bvec, dvals, m, info)
    m = _add_clearance_rows(p_rwp, p_tool, params[P_HAND_R], int(params[P_HAND_LAST]), obstacles, J_world, x_k, params, A, bvec, dvals, m, info)
    return A, bvec, dvals, m


@njit(cache=True)
def ik_iteration(J_tool, J_world, p_tool, R_tool, p_rep, p_rwp, target_p, target_R, W, obstacles, params, do_step, out_x, active, info):
    """Errors at the iterate ``W[W_Q]`` (FK/Jacobians given) into ``info``, then maybe one QP step.

    ``do_step``: 0 = no step, 1 = a step unless converged (errors within ``params[P_CONV_POS]`` and
    ``params[P_CONV_ROT]``), 2 = a step in any case (the tick's first: smoothing and posture act
    even on a goal already reached). A step overwrites ``W[W_X]`` and ``W[W_Q]`` (clipped into the
    absolute bounds) and returns the largest joint change (rad); no step returns -1.
    """
    x_k = W[W_X]
    x_prev_tick = W[W_X_LAST]
    posture_offset = W[W_POSTURE]
    lo = W[W_LO]
    hi = W[W_HI]
    n = J_tool.shape[1]
    w_pos = params[P_W_POS]
    w_rot = params[P_W_ROT]
    # --- tool pose error (world frame) ---
    e = np.empty(6)
    for k in range(3):
        e[k] = target_p[k] - p_tool[k]
    rel = mat_mul_t(target_R, R_tool)
    rot = np.empty(3)
    rot_err = log3(rel, rot)
    e[3] = rot[0]
    e[4] = rot[1]
    e[5] = rot[2]
    info[I_POS_ERR] = np.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
    info[I_ROT_ERR] = rot_err
    # --- manipulability (Yoshikawa) of the unweighted tool Jacobian ---
    L, pd = cholesky(mat_mul_t(J_tool, J_tool))
    manip = 0.0
    if pd:
        manip = 1.0
        for r in range(6):
            manip *= L[r, r]  # sqrt(det(J J^T)) = prod(diag(L))
    info[I_MANIP] = manip
    # --- clearance (always measured, rows only when stepping) ---
    A, bvec, dvals, m = _constraint_rows(J_world, p_tool, p_rep, p_rwp, W, obstacles, params, info)
    if do_step == 0 or (do_step == 1 and info[I_POS_ERR] <= params[P_CONV_POS] and rot_err <= params[P_CONV_ROT]):
        return -1.0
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
    w_sing = 0.0
    if manip < th:
        ratio = 1.0 - manip / th
        w_sing = params[P_DAMP_SING] * ratio * ratio
        mu += w_sing
    # --- the null-space step we would like (redundant DOF): posture, then clearance ---
    N = _null_projector(Jw, mu)  # symmetric
    dt = params[P_DT]
    x_null = mat_vec(N, posture_offset) * min(1.0, params[P_POSTURE_GAIN] * dt)
    comfort = params[P_MARGIN] + params[P_COMFORT]
    push = np.zeros(n)
    for i in range(2 * n, m):
        if dvals[i] >= comfort:
            continue
        h = mat_vec(N, A[i, :])  # null-space part of the clearance gradient (m/rad)
        hh = np.sum(h * h)
        if hh < 1e-12:
            continue
        inward = np.sum(h * x_null)
        if inward < 0.0:  # the posture yields: drop its part that closes in on the body, fading in
            depth = min(1.0, 2.0 * (comfort - dvals[i]) / max(params[P_COMFORT], 1e-9))
            x_null -= h * (depth * inward / hh)
        # minimum-norm null-space step that wins back a share of the missing clearance
        push += h * (min(1.0, params[P_CLEAR_GAIN] * dt) * (comfort - dvals[i]) / hh)
    x_null += push
    cap = params[P_NULL_SPEED] * dt
    big = 0.0
    for s in range(n):
        big = max(big, abs(x_null[s]))
    if big > cap:
        x_null *= cap / big
    # --- QP cost ---
    w_vel = params[P_W_VEL]
    w_acc = params[P_W_ACC]
    H = mat_t_mul(Jw, Jw)
    target = ew + mat_vec(Jw, x_k)
    # near a singularity (and only while the goal is missed by more than a few mm) the posture wish
    # also acts outside the null space: at the fold of a stretched elbow the task cannot tell the two
    # branches apart, and this decides for the posture's side
    fade = min(1.0, enorm / params[P_SING_POSTURE_ERR])
    w_sp = 0.0
    th_sp = params[P_SING_POSTURE_MANIP]
    if manip < th_sp:
        near = 1.0 - manip / th_sp
        w_sp = params[P_DAMP_SING] * params[P_SING_POSTURE] * near * near * fade * fade
    c = -mat_t_vec(Jw, target) - mu * x_k - (w_vel + w_sp) * x_null - w_acc * x_prev_tick
    diag = mu + w_vel + w_acc + w_sp
    for s in range(n):
        H[s, s] += diag
    for s in range(n):
        out_x[s] = min(max(x_k[s], lo[s]), hi[s])
    iters = solve_qp_active_set(H, c, A, bvec, m, out_x, active, int(params[P_QP_ITER]))
    for s in range(n):
        out_x[s] = min(max(out_x[s], lo[s]), hi[s])
    info[I_QP_ITER] = iters
    return _apply_step(W, out_x, x_k, active, info, m)


@njit(cache=True)
def _apply_step(W, out_x, x_k, active, info, m):
    """Flags the active rows in ``info`` (a joint/velocity bound among the first 2n, clearance after) and
    makes ``x_k + step`` the tick's joint step ``W[W_X]`` and ``W[W_Q]``, inside the absolute joint limits.
    Returns the largest change of the step (rad), the iteration's convergence measure."""
    n = W.shape[1]
    for i in range(2 * n):
        if active[i]:
            info[I_BOUND_ACTIVE] = 1.0
    for i in range(2 * n, m):
        if active[i]:
            info[I_COLLISION_ACTIVE] = 1.0
    moved = 0.0
    for s in range(n):
        q_new = min(max(W[W_Q_PREV, s] + out_x[s], W[W_LO_ABS, s]), W[W_HI_ABS, s])
        x_new = q_new - W[W_Q_PREV, s]
        moved = max(moved, abs(x_new - x_k[s]))
        W[W_X, s] = x_new
        W[W_Q, s] = q_new
    return moved


@njit(cache=True)
def joint_goal_step(J_world, p_tool, p_rep, p_rwp, W, obstacles, params, goal_x, out_x, active, info):
    """One step toward the joint step ``goal_x`` (rad) instead of the tool goal: the escape from a dead end.

    Minimises |x - goal_x|^2 under the same rows as :func:`ik_iteration` (joint limits, the tick's
    velocity bound, clearance from the body), so the arm moves through joint space within every
    hard bound. Overwrites ``W[W_X]`` and ``W[W_Q]``; returns the largest joint change (rad).
    """
    n = W.shape[1]
    A, bvec, dvals, m = _constraint_rows(J_world, p_tool, p_rep, p_rwp, W, obstacles, params, info)
    H = np.zeros((n, n))
    c = np.empty(n)
    x_k = W[W_X]
    for s in range(n):
        H[s, s] = 1.0
        c[s] = -goal_x[s]
        out_x[s] = min(max(x_k[s], W[W_LO, s]), W[W_HI, s])
    solve_qp_active_set(H, c, A, bvec, m, out_x, active, int(params[P_QP_ITER]))
    info[I_BOUND_ACTIVE] = 0.0
    info[I_COLLISION_ACTIVE] = 0.0
    return _apply_step(W, out_x, x_k, active, info, m)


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
