"""``sdc robot``: the robot model the IK and the simulated arm use."""

from __future__ import annotations

import argparse
import json


def register(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "robot",
        help="show the DRC-Hubo+ right-arm model (URDF, joints, limits, tool frame)",
        description="Example: sdc robot info --json",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    actions = parser.add_subparsers(dest="robot_action", metavar="ACTION")
    info = actions.add_parser(
        "info",
        help="URDF path, arm joints with limits, tool frame and start configuration",
        description="Example: sdc robot info --json\n\nPrints the URDF's path, the seven arm joints with their "
        "position (rad) and velocity (rad/s) limits, the tool frame and the start configuration.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    info.add_argument(
        "--json", action="store_true", help="print one JSON object (keys urdf, joints, tool_frame, start_q_rad, self_collision, ...)"
    )
    info.set_defaults(func=_info)
    parser.set_defaults(func=lambda args: _usage(parser))
    return parser


def _usage(parser: argparse.ArgumentParser) -> int:
    parser.print_help()
    return 2


def _info(args) -> int:
    from solver.robot import OBSTACLES, load_arm_model
    from solver.robot.self_collision import FOREARM_RADIUS_M, HAND_RADIUS_M

    summary = load_arm_model().describe()
    summary["self_collision"] = {
        "obstacles": [{"name": c.name, "a_m": list(c.a), "b_m": list(c.b), "radius_m": c.radius} for c in OBSTACLES],
        "arm_capsules": [
            {"name": "forearm", "from": "REP", "to": "RWP", "radius_m": FOREARM_RADIUS_M},
            {"name": "hand", "from": "RWP", "to": "tool", "radius_m": HAND_RADIUS_M},
        ],
    }
    if args.json:
        print(json.dumps(summary))
        return 0
    print(f"urdf:       {summary['urdf']}")
    print(f"base frame: {summary['base_frame']} (task frame: x forward, y left, z up; m)")
    print(f"tool frame: {summary['tool_frame']} (0.11 m below RWR along its -z, between the fingers)")
    print("joints (chain order):")
    print(f"  {'name':<5} {'lower rad':>10} {'upper rad':>10} {'vel rad/s':>10}")
    for j in summary["joints"]:
        print(f"  {j['name']:<5} {j['lower_rad']:>10.3f} {j['upper_rad']:>10.3f} {j['velocity_rad_s']:>10.2f}")
    start = ", ".join(f"{x:.3f}" for x in summary["start_q_rad"])
    tool = ", ".join(f"{x:.3f}" for x in summary["start_tool_position_m"])
    print(f"start_q (rad): [{start}] -> tool at ({tool}) m")
    print(f"finger joints (not used by the IK): {', '.join(summary['finger_joints'])}")
    capsules = ", ".join(f"{c['name']} r={c['radius_m']:.2f} m" for c in summary["self_collision"]["obstacles"])
    print(f"self-collision: forearm and hand capsules kept clear of {capsules}")
    return 0
