# Franka Emika Panda (7 joints), its URDF and meshes from example-robot-data (pip extra [arms]).
# Frames: panda_link0 (the base on the table) is the task frame (x forward, y left, z up; m).
name: panda
title: Franka Emika Panda
urdf: example-robot-data:robots/panda_description/urdf/panda.urdf
base_frame: panda_link0
tool_frame: panda_hand_tcp        # between the fingertips, 0.1034 m beyond the flange on joint 7's axis
joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
velocity_limit_rad_s: 1.5
velocity_limit_note: >-
  The URDF's 2.175 rad/s (joints 1-4) and 2.61 rad/s (joints 5-7) are Franka's documented maxima, not
  placeholders; the study runs every arm at 1.5 rad/s, a safe rate beside a person (decision 15).
limits_source: >-
  Position and velocity limits of the URDF equal Franka's documented joint limits (FCI "Robot and
  interface specifications": q1,q3,q5,q7 +-2.8973, q2 +-1.7628, q4 [-3.0718, -0.0698], q6 [-0.0175,
  3.7525] rad; 2.175/2.61 rad/s).
start_q_rad: [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]   # hand down at about (0.46, 0, 0.40) m, elbow up
self_collision:
  obstacles:                      # the base and the shoulder column (base frame, m)
    - {name: base_column, a_m: [-0.04, 0.0, 0.0], b_m: [0.0, 0.0, 0.40], radius_m: 0.11}
  forearm: {from_joint: panda_joint4, to: panda_joint6, radius_m: 0.07}
  hand: {from_joint: panda_joint6, to: tool, radius_m: 0.08}
mimicry: {rotation_mocap_to_robot: [0.0, 0.0, 0.0, 1.0], translation_scale: 1.0}
