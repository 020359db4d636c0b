# Universal Robots UR5 (6 joints), its URDF and meshes from example-robot-data (pip extra [arms]).
# Frames: base_link (the base on the table) is the task frame (x forward, y left, z up; m).
name: ur5
title: Universal Robots UR5
urdf: example-robot-data:robots/ur_description/urdf/ur5_joint_limited_robot.urdf
base_frame: base_link
tool_frame: tool0                 # the flange, on wrist 3's axis
joints: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint]
velocity_limit_rad_s: 1.5
velocity_limit_note: >-
  The URDF's 3.15 rad/s (base, shoulder, elbow) and 3.2 rad/s (wrists) are about UR's documented
  180 deg/s maxima, not placeholders; the study runs every arm at 1.5 rad/s, a safe rate beside a
  person (decision 15).
limits_source: >-
  The joint-limited UR5 URDF of example-robot-data: +-pi rad on every joint (the hardware turns +-2 pi;
  +-pi keeps one IK branch per pose); velocities from the URDF.
start_q_rad: [-0.30, -1.58, 2.02, -0.45, 1.27, 0.0]   # tool forward (+x) at about (0.45, 0, 0.25) m
self_collision:
  obstacles:                      # the base and the shoulder column (base frame, m)
    - {name: base_column, a_m: [0.0, 0.0, 0.0], b_m: [0.0, 0.0, 0.16], radius_m: 0.09}
  forearm: {from_joint: elbow_joint, to: wrist_2_joint, radius_m: 0.06}
  hand: {from_joint: wrist_2_joint, to: tool, radius_m: 0.06}
mimicry: {rotation_mocap_to_robot: [0.0, 0.0, 0.0, 1.0], translation_scale: 1.0}
