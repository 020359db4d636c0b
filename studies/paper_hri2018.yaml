# The user study of Rakita, Mutlu, Gleicher & Hiatt, "Shared Dynamic Curves: A Shared-Control
# Telemanipulation Method for Motor Task Training", HRI 2018 (sections 5.3-5.4), as data.
#
# Frame: the DRC-Hubo+ torso frame (x forward, y left, z up), metres. The right shoulder is near
# (0.03, -0.23, 0.21); the tool starts with the elbow bent, pointing forward. Rotation vectors (rad)
# are relative to the robot's initial tool orientation of each task. Where the paper is silent
# (object placement, tolerances) the values are plausible choices for this arm, documented here.
name: shared-dynamic-curves-hri2018
version: 1
citation: "Rakita et al., HRI 2018, sections 5.3-5.4"
length_per_radian_m: 0.1      # 1 rad of tool rotation counts as 10 cm in 6D distances
control_rate_hz: 100          # the paper's Vicon rate
trials_per_task: 6            # decision 3: pre-test, 4 training, post-test
trial_time_limit_s: 120       # t_max
countdown_s: 5
practice_max_s: 240
sdc: {n_particles: 30, a: 0.01, v_max_m: 0.01, weight_ratios: [1, 1, 1]}
svf: {k_b: 0.2, error_saturation_m: 0.01}
command_speed: {hand_speed_ratio: 1.5, floor_m_s: 0.05, hand_speed_window_s: 0.1, arm_speed_share: 1.0}  # the command never lunges: <= 1.5 x the hand's speed (or 5 cm/s), and no faster than the arm follows
measures: {e_max: 20}

# Other arms: the study frame moved into each arm's base frame (x forward, y left, z up; m), so the
# tasks sit in front of the arm at a height it reaches with clearance (checked when the study loads).
placements:
  panda: {translation_m: [0.05, 0.22, 0.45]}   # the workspace centre ~0.5 m ahead, 0.2-0.45 m above the base
  ur5: {translation_m: [0.05, 0.22, 0.30]}     # ~0.5 m ahead, 0.1-0.3 m above the base

tasks:
  toy_on_peg:
    title: Toy on peg
    description: Grasp the square block on peg A, slide it up off the peg, thread it onto peg B.
    start_pose: [0.40, -0.22, -0.05, 0, 0, 0]
    segments:
      - name: grasp block
        waypoints: [[0.45, -0.15, -0.20, 0, 0, 0]]
        gripper: closed
      - name: lift block off peg
        waypoints: [[0.45, -0.15, -0.05, 0, 0, 0]]
        gripper: closed
      - name: drop block on other peg
        waypoints: [[0.45, -0.40, -0.05, 0, 0, 0], [0.45, -0.40, -0.20, 0, 0, 0]]
        gripper: open
    objects:
      - {name: table, shape: box, center_m: [0.45, -0.28, -0.33], size_m: [0.40, 0.60, 0.04], color: [150, 120, 90]}
      - {name: peg A, shape: cylinder, center_m: [0.45, -0.15, -0.25], size_m: [0.008, 0.0, 0.12], color: [200, 200, 200]}
      - {name: peg B, shape: cylinder, center_m: [0.45, -0.40, -0.25], size_m: [0.008, 0.0, 0.12], color: [200, 200, 200]}
      - {name: block, shape: box, center_m: [0.45, -0.15, -0.20], size_m: [0.05, 0.05, 0.02], color: [220, 60, 60], graspable: true}

  pouring:
    title: Pouring
    description: Grasp cup A, carry it to cup B, pour the beads, balance cup A back on its upside-down stand.
    start_pose: [0.40, -0.22, -0.05, 0, 0, 0]
    segments:
      - name: grasp cup
        waypoints: [[0.42, -0.15, -0.18, 0, 0, 0]]
        gripper: closed
      - name: approach other cup
        waypoints: [[0.42, -0.15, -0.02, 0, 0, 0], [0.45, -0.33, -0.02, 0, 0, 0]]
        gripper: closed
      - name: pour
        # The rotation curve: roll about the forward axis until the cup pours toward cup B (-y).
        waypoints: [[0.45, -0.33, -0.02, 1.75, 0, 0]]
        goal_tolerance_rad: 0.15
        gripper: closed
      - name: balance cup on starting cup
        waypoints: [[0.45, -0.33, -0.02, 0, 0, 0], [0.42, -0.15, -0.02, 0, 0, 0], [0.42, -0.15, -0.18, 0, 0, 0]]
        gripper: open
    objects:
      - {name: table, shape: box, center_m: [0.45, -0.28, -0.33], size_m: [0.40, 0.60, 0.04], color: [150, 120, 90]}
      - {name: stand, shape: cylinder, center_m: [0.42, -0.15, -0.27], size_m: [0.035, 0.0, 0.08], color: [120, 160, 220]}
      - {name: cup A, shape: cylinder, center_m: [0.42, -0.15, -0.18], size_m: [0.035, 0.0, 0.10], color: [60, 120, 220], graspable: true}
      - {name: cup B, shape: cylinder, center_m: [0.45, -0.42, -0.26], size_m: [0.04, 0.0, 0.10], color: [240, 200, 60]}

  stirring:
    title: Stirring
    description: Stir five times around the central tube of the bundt pan, as fast as possible without hitting its edges.
    start_pose: [0.53, -0.25, -0.20, 0, 0, 0]
    proficiency: edge_hits
    segments:
      - name: stir five laps
        circle: {center_m: [0.45, -0.25, -0.20], normal: [0, 0, 1], radius_m: 0.08, start_toward_m: [0.53, -0.25, -0.20]}
        laps: 5
    edge_band: {center_m: [0.45, -0.25, -0.20], inner_radius_m: 0.055, outer_radius_m: 0.105, release_m: 0.005}
    objects:
      - {name: table, shape: box, center_m: [0.45, -0.25, -0.33], size_m: [0.40, 0.50, 0.04], color: [150, 120, 90]}
      - {name: bundt pan, shape: ring, center_m: [0.45, -0.25, -0.27], size_m: [0.115, 0.045, 0.08], color: [170, 170, 180]}

conditions:
  sdc:
    title: Shared Dynamic Curves
    schedule:
      - {controller: direct}
      - {controller: sdc, w1: 0.1}
      - {controller: sdc, w1: 0.4}
      - {controller: sdc, w1: 0.7}
      - {controller: sdc, w1: 1.0}
      - {controller: direct}
  svf:
    title: Scaffolded Virtual Fixtures
    schedule:
      - {controller: direct}
      - {controller: svf, k_u: 0.1}
      - {controller: svf, k_u: 0.4}
      - {controller: svf, k_u: 0.7}
      - {controller: svf, k_u: 1.0}
      - {controller: direct}
  direct:
    title: Underhelping (direct mimicry)
    schedule:
      - {controller: direct}
      - {controller: direct}
      - {controller: direct}
      - {controller: direct}
      - {controller: direct}
      - {controller: direct}
  overhelp:
    # Decision 2: the paper's "1.0" read as the maximum-assistance end of the dial (w1 = 0.1).
    title: Overhelping
    schedule:
      - {controller: direct}
      - {controller: sdc, w1: 0.1}
      - {controller: sdc, w1: 0.1}
      - {controller: sdc, w1: 0.1}
      - {controller: sdc, w1: 0.1}
      - {controller: direct}

questionnaire:
  points: 7
  items:
    - {scale: fluency, text: "The robot and I worked fluently together as a team."}
    - {scale: fluency, text: "The robot contributed to the effectiveness of our team."}
    - {scale: robot_intelligence, text: "I felt the robot was intelligent."}
    - {scale: robot_intelligence, text: "The robot was able to independently make decisions through the tasks."}
    - {scale: robot_intelligence, text: "The robot had an understanding of the task."}
    - {scale: trust, text: "I trusted the robot to do the right thing at the right time."}
    - {scale: trust, text: "The robot was trustworthy."}
    - {scale: goal_understanding, text: "The robot perceives accurately what my goals are."}
    - {scale: goal_understanding, text: "The robot does not understand what I am trying to accomplish.", inverted: true}
    - {scale: goal_understanding, text: "The robot and I are working towards mutually agreed upon goals."}
