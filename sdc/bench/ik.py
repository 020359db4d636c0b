"""IK speed and tracking: the stirring circle and a pouring motion at 100 Hz, one solve per tick.

Both paths start from the arm's start configuration: 2 s of approach to the path's first pose
(not timed, not scored), then the path. Stirring: a horizontal circle of radius 0.08 m around
(0.45, -0.25, -0.20) m in the torso frame, 4 s a lap, the tool orientation of start_q. Pouring:
a 2 s minimum-jerk line from (0.45, -0.15, -0.05) to (0.45, -0.33, -0.02) m while the tool rolls
1.75 rad about the task x axis, 1 s hold, and back. Excursions: the hand leaves the workspace from
the start pose (0.9 m along +z, +x+z, +x-z and +x at 0.5 m/s: up to 0.4 m past the arm's reach),
stays 0.3 s and comes back to hold the start pose 1 s, then a wrist flip (pi about the tool's x
axis at 4 rad/s, 0.5 s held, back, 3 s held); the stall watch, seed search and escape run
here if anywhere. Times are wall-clock per ``IkSolver.solve`` (``cpu_median_us``, ``cpu_p99_us``,
``cpu_max_us``: the thread's CPU time per solve, what the tick costs without the machine's other load); ``median_us``, ``p99_us`` and
``max_us`` (the worst tick) cover all three paths, each path also has its own. ``escape_searches``,
``escapes`` and ``escape_ticks`` count how often a stall search began, an escape started and ticks
were spent escaping; ``reconverge_max_s`` is the longest time from an excursion's hand coming to
rest to the tool within 5 mm of it.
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
EXCURSION_M = 0.9
EXCURSION_SPEED_M_S = 0.5
EXCURSION_DIRECTIONS = ((0.0, 0.0, 1.0), (1.0, 0.0, 1.0), (1.0, 0.0, -1.0), (1.0, 0.0, 0.0))
EXCURSION_HOLD_OUT_S = 0.3
EXCURSION_HOLD_IN_S = 1.0
RECONVERGED_M = 0.005
FLIP_SPEED_RAD_S = 4.0
FLIP_HOLD_S = 0.5
FLIP_REST_S = 3.0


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


def excursion_path(start_p: np.ndarray, R_start: np.ndarray) -> tuple[list[tuple[np.ndarray, np.ndarray]], list[tuple[int, int]]]:
    """Goals of the excursions out of reach and back, and (tick index, ticks held) where each return comes to rest."""
    out: list[tuple[np.ndarray, np.ndarray]] = []
    rests = []
    n = int(round(EXCURSION_M / EXCURSION_SPEED_M_S / DT_S))
    for d in EXCURSION_DIRECTIONS:
        far = start_p + EXCURSION_M * np.array(d) / np.linalg.norm(d)
        out += [(start_p + (far - start_p) * (k / n), R_start) for k in range(1, n + 1)]
        out += [(far, R_start)] * int(round(EXCURSION_HOLD_OUT_S / DT_S))
        out += [(far + (start_p - far) * (k / n), R_start) for k in range(1, n + 1)]
        hold = int(round(EXCURSION_HOLD_IN_S / DT_S))
        rests.append((len(out), hold))
        out += [(start_p, R_start)] * hold
    # a wrist flip: the tool turned by pi about its own x axis at 4 rad/s and back (the orientation drives
    # the elbow through its fold: the escape runs here)
    m = int(round(np.pi / FLIP_SPEED_RAD_S / DT_S))
    turn = [Rotation.from_rotvec(R_start[:, 0] * np.pi * k / m).as_matrix() @ R_start for k in range(1, m + 1)]
    out += [(start_p, R) for R in turn] + [(start_p, turn[-1])] * int(round(FLIP_HOLD_S / DT_S))
    out += [(start_p, R) for R in reversed(turn[:-1])] + [(start_p, R_start)]
    hold = int(round(FLIP_REST_S / DT_S))
    rests.append((len(out), hold))
    out += [(start_p, R_start)] * hold
    return out, rests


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
    cpu = np.empty(len(path), dtype=np.int64)
    errors = np.empty(len(path))
    pos_err = rot_err = speed = 0.0
    clearance = np.inf
    clipped = 0
    unreached = 0
    for i, (goal_p, goal_R) in enumerate(path):
        c0 = time.thread_time_ns()
        t0 = time.perf_counter_ns()
        res = solver.solve(goal_p, goal_R, q, DT_S)
        times[i] = time.perf_counter_ns() - t0
        cpu[i] = time.thread_time_ns() - c0
        speed = max(speed, float(np.max(np.abs(res.q - q))) / DT_S)
        q = res.q
        errors[i] = res.position_error_m
        pos_err = max(pos_err, res.position_error_m)
        rot_err = max(rot_err, res.rotation_error_rad)
        clearance = min(clearance, res.min_clearance_m)
        clipped += res.clipped
        unreached += not res.reachable
    us = times / 1e3
    return {
        "times_ns": times,
        "cpu_ns": cpu,
        "errors_m": errors,
        "median_us": float(np.median(us)),
        "p99_us": float(np.percentile(us, 99)),
        "max_us": float(np.max(us)),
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
    before = solver.escape_counts
    path, rests = excursion_path(model.fk(model.start_q)[0], R_start)
    exc = track(solver, model, path)
    counts = {k: v - before[k] for k, v in solver.escape_counts.items()}
    exc["reconverge_s"] = [_reconverge_s(exc["errors_m"], r, n) for r, n in rests]
    for r in (stir, pour, exc):
        r.pop("errors_m")
    times_us = np.concatenate([stir.pop("times_ns"), pour.pop("times_ns"), exc.pop("times_ns")]) / 1e3
    cpu_us = np.concatenate([stir.pop("cpu_ns"), pour.pop("cpu_ns"), exc.pop("cpu_ns")]) / 1e3
    return {
        "median_us": float(np.median(times_us)),
        "p99_us": float(np.percentile(times_us, 99)),
        "max_us": float(np.max(times_us)),
        "solves": int(times_us.size),
        "cpu_median_us": float(np.median(cpu_us)),
        "cpu_p99_us": float(np.percentile(cpu_us, 99)),
        "cpu_max_us": float(np.max(cpu_us)),
        "rate_hz": 1.0 / DT_S,
        "target_median_us": 100.0,
        "stirring": stir,
        "pouring": pour,
        "excursions": exc,
        "escape_searches": counts["searches"],
        "escapes": counts["escapes"],
        "escape_ticks": counts["escape_ticks"],
        "reconverge_max_s": max(exc["reconverge_s"]),
        "max_position_error_m": max(stir["max_position_error_m"], pour["max_position_error_m"]),
        "max_rotation_error_rad": max(stir["max_rotation_error_rad"], pour["max_rotation_error_rad"]),
    }


def _reconverge_s(errors: np.ndarray, rest: int, ticks: int) -> float:
    """Seconds from tick ``rest`` until the position error stays under RECONVERGED_M for the rest of its ``ticks`` held."""
    hold = errors[rest:rest + ticks]
    bad = np.nonzero(hold >= RECONVERGED_M)[0]
    return float(0.0 if bad.size == 0 else (bad[-1] + 1) * DT_S)


def describe(result: dict) -> str:
    lines = [
        f"IK solve: median {result['median_us']:.1f} us, p99 {result['p99_us']:.1f} us, max {result['max_us']:.0f} us "
        f"over {result['solves']} solves at {result['rate_hz']:.0f} Hz (target <= {result['target_median_us']:.0f} us median); "
        f"CPU per solve median {result['cpu_median_us']:.1f} us, p99 {result['cpu_p99_us']:.1f} us, max {result['cpu_max_us']:.0f} us"
    ]
    for name in ("stirring", "pouring"):
        r = result[name]
        lines.append(
            f"  {name:<9} max error {r['max_position_error_m'] * 1e3:.4f} mm, {r['max_rotation_error_rad']:.2e} rad; "
            f"max joint speed {r['max_joint_speed_rad_s']:.2f} rad/s; min clearance {r['min_clearance_m'] * 1e3:.1f} mm; "
            f"clipped {r['clipped_ticks']}/{r['ticks']} ticks"
        )
    e = result["excursions"]
    lines.append(
        f"  excursions out of reach: solve median {e['median_us']:.1f} us, p99 {e['p99_us']:.1f} us, max {e['max_us']:.0f} us; "
        f"back within 5 mm {', '.join(f'{s:.2f}' for s in e['reconverge_s'])} s after the hand came to rest; "
        f"{result['escape_searches']} stall searches, {result['escapes']} escapes ({result['escape_ticks']} ticks)"
    )
    return "\n".join(lines)
