"""``sdc robot``: the robot model the IK and the simulated arm use."""

from __future__ import annotations

import argparse
import json


def register(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "robot",
        help="show the arm model (URDF, joints, limits, tool frame; the DRC-Hubo+ right arm by default)",
        description="Example: sdc robot info --json\n         sdc robot info --robot panda",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    actions = parser.add_subparsers(dest="robot_action", metavar="ACTION")
    info = actions.add_parser(
        "info",
        help="URDF path, arm joints with limits, tool frame and start configuration",
        description="Example: sdc robot info --robot ur5 --json\n\nPrints the URDF's path, the chain's joints with their "
        "position (rad) and velocity (rad/s) limits, the tool frame and the start configuration.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    info.add_argument(
        "--json", action="store_true", help="print one JSON object (keys robot, urdf, joints, nq, base_frame, tool_frame, start_q_rad, self_collision, ...)"
    )
    from sdc.robot_argument import add_robot_argument

    add_robot_argument(info)
    info.set_defaults(func=_info)
    parser.set_defaults(func=lambda args: _usage(parser))
    return parser


def _usage(parser: argparse.ArgumentParser) -> int:
    parser.print_help()
    return 2


def _info(args) -> int:
    from solver.robot import load_arm_model

    model = load_arm_model()
    summary = model.describe()
    collision = model.self_collision
    names = [*model.joint_names, "tool"]
    summary["self_collision"] = {
        "obstacles": [{"name": c.name, "a_m": list(c.a), "b_m": list(c.b), "radius_m": c.radius} for c in collision.obstacles],
        "arm_capsules": [
            {"name": "forearm", "from": names[collision.forearm_joints[0]], "to": names[collision.forearm_joints[1]],
             "radius_m": collision.forearm_radius_m},
            {"name": "hand", "from": names[collision.hand_joints[0]], "to": "tool", "radius_m": collision.hand_radius_m},
        ],
    }
    if args.json:
        print(json.dumps(summary))
        return 0
    print(f"robot:      {summary['robot']} ({summary['title']}; {summary['description_file']})")
    print(f"urdf:       {summary['urdf']}")
    print(f"base frame: {summary['base_frame']} (task frame: x forward, y left, z up; m)")
    print(f"tool frame: {summary['tool_frame']}")
    print(f"joints (chain order, {summary['nq']}):")
    width = max(len(j["name"]) for j in summary["joints"])
    print(f"  {'name':<{width}} {'lower rad':>10} {'upper rad':>10} {'vel rad/s':>10} {'URDF vel':>9}")
    for j in summary["joints"]:
        print(f"  {j['name']:<{width}} {j['lower_rad']:>10.4f} {j['upper_rad']:>10.4f} {j['velocity_rad_s']:>10.2f} "
              f"{j['urdf_velocity_rad_s']:>9.3f}")
    if summary["velocity_limit_note"]:
        print(f"velocity limits: {summary['velocity_limit_note']}")
    if summary["limits_source"]:
        print(f"limits: {summary['limits_source']}")
    start = ", ".join(f"{x:.3f}" for x in summary["start_q_rad"])
    tool = ", ".join(f"{x:.3f}" for x in summary["start_tool_position_m"])
    print(f"start_q (rad): [{start}] -> tool at ({tool}) m")
    if summary["finger_joints"]:
        print(f"other joints (locked, not used by the IK): {', '.join(summary['finger_joints'])}")
    capsules = ", ".join(f"{c['name']} r={c['radius_m']:.2f} m" for c in summary["self_collision"]["obstacles"])
    print(f"self-collision: forearm and hand capsules kept clear of {capsules}")
    return 0
