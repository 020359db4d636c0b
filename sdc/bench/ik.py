"""IK speed and tracking: the stirring circle and a pouring motion at 100 Hz, one solve per tick.

Both paths start from the arm's start configuration: 2 s of approach to the path's first pose
(not timed, not scored), then the path. Stirring: a horizontal circle of radius 0.08 m around
(0.45, -0.25, -0.20) m in the torso frame, 4 s a lap, the tool orientation of start_q. Pouring:
a 2 s minimum-jerk line from (0.45, -0.15, -0.05) to (0.45, -0.33, -0.02) m while the tool rolls
1.75 rad about the task x axis, 1 s hold, and back. Times are wall-clock per ``IkSolver.solve``.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.spatial.transform import Rotation

KEY = "ik"

DT_S = 0.01
CIRCLE_CENTRE_M = (0.45, -0.25, -0.20)
CIRCLE_RADIUS_M = 0.08
LAP_S = 4.0
POUR_FROM_M = (0.45, -0.15, -0.05)
POUR_TO_M = (0.45, -0.33, -0.02)
POUR_ROLL_RAD = 1.75
POUR_MOVE_S = 2.0
POUR_HOLD_S = 1.0
APPROACH_S = 2.0


def _min_jerk(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


def circle_path(R_start: np.ndarray, laps: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Goals (position m, rotation) of the stirring circle, one per 10 ms tick."""
    c = np.array(CIRCLE_CENTRE_M)
    n = int(round(laps * LAP_S / DT_S))
    out = []
    for k in range(n + 1):
        th = 2.0 * np.pi * k * DT_S / LAP_S
        out.append((c + CIRCLE_RADIUS_M * np.array([np.cos(th), np.sin(th), 0.0]), R_start))
    return out


def pour_path(R_start: np.ndarray, pours: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Goals of the pouring motion: line + roll about the task x axis, hold, back; ``pours`` times."""
    a, b = np.array(POUR_FROM_M), np.array(POUR_TO_M)
    move = int(round(POUR_MOVE_S / DT_S))
    hold = int(round(POUR_HOLD_S / DT_S))
    out = []
    for _ in range(pours):
        for forward in (True, False):
            for k in range(move + 1):
                s = _min_jerk(k / move)
                s = s if forward else 1.0 - s
                R = Rotation.from_rotvec([POUR_ROLL_RAD * s, 0.0, 0.0]).as_matrix() @ R_start
                out.append((a + s * (b - a), R))
            out.extend([out[-1]] * hold)
    return out


def _approach(start_p, start_R, goal_p, goal_R) -> list[tuple[np.ndarray, np.ndarray]]:
    n = int(round(APPROACH_S / DT_S))
    rv = Rotation.from_matrix(goal_R @ start_R.T).as_rotvec()
    out = []
    for k in range(n + 1):
        s = _min_jerk(k / n)
        out.append((start_p + s * (goal_p - start_p), Rotation.from_rotvec(s * rv).as_matrix() @ start_R))
    return out


def track(solver, model, path) -> dict:
    """Run the approach, then ``path``; return per-solve times (ns) and the path's tracking numbers."""
    q = np.array(model.start_q)
    p0, R0 = model.fk(q)
    solver.reset()
    for goal_p, goal_R in _approach(p0, R0, *path[0]):
        q = solver.solve(goal_p, goal_R, q, DT_S).q
    times = np.empty(len(path), dtype=np.int64)
    pos_err = rot_err = speed = 0.0
    clearance = np.inf
    clipped = 0
    unreached = 0
    for i, (goal_p, goal_R) in enumerate(path):
        t0 = time.perf_counter_ns()
        res = solver.solve(goal_p, goal_R, q, DT_S)
        times[i] = time.perf_counter_ns() - t0
        speed = max(speed, float(np.max(np.abs(res.q - q))) / DT_S)
        q = res.q
        pos_err = max(pos_err, res.position_error_m)
        rot_err = max(rot_err, res.rotation_error_rad)
        clearance = min(clearance, res.min_clearance_m)
        clipped += res.clipped
        unreached += not res.reachable
    return {
        "times_ns": times,
        "max_position_error_m": pos_err,
        "max_rotation_error_rad": rot_err,
        "max_joint_speed_rad_s": speed,
        "min_clearance_m": float(clearance),
        "clipped_ticks": int(clipped),
        "unreached_ticks": int(unreached),
        "ticks": len(path),
    }


def run(quick: bool = False) -> dict:
    from solver.robot import IkSolver, load_arm_model

    model = load_arm_model()
    solver = IkSolver(model)  # compiles (or loads) the kernels and warms up
    R_start = model.fk(model.start_q)[1]
    stir = track(solver, model, circle_path(R_start, 1 if quick else 5))
    pour = track(solver, model, pour_path(R_start, 1 if quick else 3))
    times_us = np.concatenate([stir.pop("times_ns"), pour.pop("times_ns")]) / 1e3
    return {
        "median_us": float(np.median(times_us)),
        "p99_us": float(np.percentile(times_us, 99)),
        "max_us": float(np.max(times_us)),
        "solves": int(times_us.size),
        "rate_hz": 1.0 / DT_S,
        "target_median_us": 100.0,
        "stirring": stir,
        "pouring": pour,
        "max_position_error_m": max(stir["max_position_error_m"], pour["max_position_error_m"]),
        "max_rotation_error_rad": max(stir["max_rotation_error_rad"], pour["max_rotation_error_rad"]),
    }


def describe(result: dict) -> str:
    lines = [
        f"IK solve: median {result['median_us']:.1f} us, p99 {result['p99_us']:.1f} us, max {result['max_us']:.0f} us "
        f"over {result['solves']} solves at {result['rate_hz']:.0f} Hz (target <= {result['target_median_us']:.0f} us median)"
    ]
    for name in ("stirring", "pouring"):
        r = result[name]
        lines.append(
            f"  {name:<9} max error {r['max_position_error_m'] * 1e3:.4f} mm, {r['max_rotation_error_rad']:.2e} rad; "
            f"max joint speed {r['max_joint_speed_rad_s']:.2f} rad/s; min clearance {r['min_clearance_m'] * 1e3:.1f} mm; "
            f"clipped {r['clipped_ticks']}/{r['ticks']} ticks"
        )
    return "\n".join(lines)
