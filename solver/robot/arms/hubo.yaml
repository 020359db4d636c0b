# The DRC-Hubo+ right arm (the default arm; see shared/reference/drc-hubo-right-arm.md).
# Frames: Body_Torso is the task frame (x forward, y to the robot's left, z up; m). Angles in rad.
name: hubo
title: DRC-Hubo+ right arm
urdf: ../drc_hubo_right_arm.urdf
base_frame: Body_Torso
tool_frame: tool                  # 0.11 m below the RWR origin along RWR's -z, between the fingers
joints: [RSP, RSR, RSY, REP, RWY, RWP, RWR]
velocity_limit_rad_s: null        # the project's URDF already holds 1.5 rad/s (decision 15)
velocity_limit_note: >-
  The source URDF lists 10 rad/s for every arm joint, a placeholder; the project's URDF sets
  1.5 rad/s, a safe rate beside a person (decision 15).
limits_source: position limits from the DRC-Hubo+ model's URDF (shared/reference/drc-hubo-right-arm.md)
start_q_rad: [0.0, 0.0, 0.0, -1.57, 0.0, 0.0, 0.0]   # upper arm down, elbow bent ~90 deg, hand forward
self_collision:
  obstacles:                      # the robot's own body, enclosing the URDF visuals (base frame, m)
    - {name: torso, a_m: [-0.005, 0.0, -0.20], b_m: [-0.005, 0.0, 0.17], radius_m: 0.14}
    - {name: head, a_m: [0.0, 0.0, 0.37], b_m: [0.0, 0.0, 0.37], radius_m: 0.12}
    - {name: left_arm, a_m: [0.02, 0.2295, 0.20], b_m: [0.001, 0.2295, -0.48], radius_m: 0.06}
  forearm: {from_joint: REP, to: RWP, radius_m: 0.045}
  hand: {from_joint: RWP, to: tool, radius_m: 0.05}
mimicry: {rotation_mocap_to_robot: [0.0, 0.0, 0.0, 1.0], translation_scale: 1.0}
