<?xml version="1.0"?>
<!--
  DRC-Hubo+ right arm of the Shared Dynamic Curves lab: a fixed torso (with head) as base, the seven
  arm joints RSP, RSR, RSY, REP, RWY, RWP, RWR, and a three-finger gripper.

  Source of the kinematics: data/urdf/drchubo/drchubo.urdf of the DART simulator (dartsim/dart,
  BSD licence), as tabulated in shared/reference/drc-hubo-right-arm.md. Joint origins, axes and
  position limits are that file's; link masses are that file's (the torso's 8.95 kg too), while the
  centres of mass and inertias here are those of the primitive shapes below (plausible, not
  measured). Visuals are primitives (boxes, cylinders, spheres) instead of the original meshes.

  Velocity limits: the source lists 10 rad/s for every arm joint, a placeholder. This model sets
  1.5 rad/s per arm joint, a deliberately low rate for a study with a person next to the robot
  (about 0.9 m/s at the tool with the arm stretched; the IK enforces it as a hard per-tick bound).
  Finger joints: 1.0 rad/s. Efforts are kept at the source's values.

  The frame "tool" is fixed 0.11 m below the RWR origin along RWR's -z axis, between the fingers.
  TSY (torso yaw) is not modelled: the study holds it fixed, so Body_Torso is the base and the
  torso frame is the task frame (x forward, y left, z up; the arm is the right one, at y < 0).
-->
<robot name="drc_hubo_right_arm">
  <material name="shell"><color rgba="0.82 0.83 0.85 1"/></material>
  <material name="joint"><color rgba="0.25 0.27 0.30 1"/></material>
  <material name="accent"><color rgba="0.85 0.45 0.10 1"/></material>
  <material name="visor"><color rgba="0.08 0.10 0.14 1"/></material>
  <link name="Body_Torso">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="8.95"/>
      <inertia ixx="0.0969583" ixy="0" ixz="0" iyy="0.0839062" iyz="0" izz="0.0466146"/>
    </inertial>
    <visual name="chest">
      <origin xyz="-0.005 0 0.09" rpy="0 0 0"/>
      <geometry><box size="0.15 0.2 0.3"/></geometry>
      <material name="shell"/>
    </visual>
    <visual name="chest_plate">
      <origin xyz="0.073 0 0.12" rpy="0 0 0"/>
      <geometry><box size="0.01 0.14 0.12"/></geometry>
      <material name="accent"/>
    </visual>
    <visual name="waist">
      <origin xyz="0 0 -0.085" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.05"/></geometry>
      <material name="joint"/>
    </visual>
    <visual name="pelvis">
      <origin xyz="0 0 -0.16" rpy="0 0 0"/>
      <geometry><box size="0.13 0.2 0.1"/></geometry>
      <material name="shell"/>
    </visual>
    <visual name="neck">
      <origin xyz="0 0 0.265" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.05"/></geometry>
      <material name="joint"/>
    </visual>
    <visual name="head">
      <origin xyz="0 0 0.37" rpy="0 0 0"/>
      <geometry><sphere radius="0.1"/></geometry>
      <material name="shell"/>
    </visual>
    <visual name="visor">
      <origin xyz="0.07 0 0.375" rpy="0 0 0"/>
      <geometry><box size="0.04 0.14 0.05"/></geometry>
      <material name="visor"/>
    </visual>
    <visual name="left_shoulder">
      <origin xyz="0.017 0.18 0.2061" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1"/></geometry>
      <material name="joint"/>
    </visual>
    <visual name="left_shoulder_roll">
      <origin xyz="0.034 0.2295 0.2061" rpy="0 1.570796327 0"/>
      <geometry><cylinder radius="0.045" length="0.07"/></geometry>
      <material name="joint"/>
    </visual>
    <visual name="left_upper_arm">
      <origin xyz="0.016 0.2295 0.0426" rpy="0 -0.1094509491 0"/>
      <geometry><cylinder radius="0.04" length="0.24"/></geometry>
      <material name="shell"/>
    </visual>
    <visual name="left_elbow">
      <origin xyz="0.031 0.2295 -0.0939" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.045" length="0.08"/></geometry>
      <material name="joint"/>
    </visual>
    <visual name="left_elbow_link">
      <origin xyz="0.016 0.2295 -0.1239" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.06"/></geometry>
      <material name="shell"/>
    </visual>
    <visual name="left_forearm">
      <origin xyz="0.001 0.2295 -0.2769" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.24"/></geometry>
      <material name="shell"/>
    </visual>
    <visual name="left_wrist">
      <origin xyz="0.001 0.2295 -0.4077" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.035" length="0.07"/></geometry>
      <material name="joint"/>
    </visual>
    <visual name="left_hand">
      <origin xyz="0.001 0.2295 -0.4802" rpy="0 0 0"/>
      <geometry><box size="0.075 0.075 0.06"/></geometry>
      <material name="accent"/>
    </visual>
  </link>
  <link name="Body_RSP">
    <inertial>
      <origin xyz="0.016 -0.05 0" rpy="0 0 0"/>
      <mass value="0.513"/>
      <inertia ixx="0.000687206" ixy="0" ixz="0" iyy="0.000519412" iyz="0" izz="0.000687206"/>
    </inertial>
    <visual name="shoulder_housing">
      <origin xyz="0.016 -0.05 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1"/></geometry>
      <material name="joint"/>
    </visual>
  </link>
  <joint name="RSP" type="revolute">
    <parent link="Body_Torso"/>
    <child link="Body_RSP"/>
    <origin xyz="0.001 -0.1305 0.2061" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14" upper="3.14" velocity="1.5" effort="100"/>
  </joint>
  <link name="Body_RSR">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.478"/>
      <inertia ixx="0.000437171" ixy="0" ixz="0" iyy="0.000437171" iyz="0" izz="0.000483975"/>
    </inertial>
    <visual name="shoulder_roll">
      <origin xyz="0 0 0" rpy="0 1.570796327 0"/>
      <geometry><cylinder radius="0.045" length="0.07"/></geometry>
      <material name="joint"/>
    </visual>
  </link>
  <joint name="RSR" type="revolute">
    <parent link="Body_RSP"/>
    <child link="Body_RSR"/>
    <origin xyz="0.033 -0.099 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14" upper="0.262" velocity="1.5" effort="100"/>
  </joint>
  <link name="Body_RSY">
    <inertial>
      <origin xyz="0.015 0 -0.1365" rpy="0 0 0"/>
      <mass value="1.352"/>
      <inertia ixx="0.0070304" ixy="0" ixz="0" iyy="0.0070304" iyz="0" izz="0.0010816"/>
    </inertial>
    <visual name="upper_arm">
      <origin xyz="0.015 0 -0.1365" rpy="0 -0.1094509491 0"/>
      <geometry><cylinder radius="0.04" length="0.24"/></geometry>
      <material name="shell"/>
    </visual>
  </link>
  <joint name="RSY" type="revolute">
    <parent link="Body_RSR"/>
    <child link="Body_RSY"/>
    <origin xyz="-0.033 0 -0.027" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="2.0" velocity="1.5" effort="100"/>
  </joint>
  <link name="Body_REP">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.268"/>
      <inertia ixx="0.000278608" ixy="0" ixz="0" iyy="0.000278608" iyz="0" izz="0.00027135"/>
    </inertial>
    <visual name="elbow">
      <origin xyz="0 0 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.045" length="0.08"/></geometry>
      <material name="joint"/>
    </visual>
    <visual name="elbow_link">
      <origin xyz="-0.015 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.06"/></geometry>
      <material name="shell"/>
    </visual>
  </link>
  <joint name="REP" type="revolute">
    <parent link="Body_RSY"/>
    <child link="Body_REP"/>
    <origin xyz="0.03 0 -0.273" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.96" upper="0.2" velocity="1.5" effort="100"/>
  </joint>
  <link name="Body_RWY">
    <inertial>
      <origin xyz="0 0 -0.131" rpy="0 0 0"/>
      <mass value="1.371"/>
      <inertia ixx="0.0071292" ixy="0" ixz="0" iyy="0.0071292" iyz="0" izz="0.0010968"/>
    </inertial>
    <visual name="forearm">
      <origin xyz="0 0 -0.131" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.24"/></geometry>
      <material name="shell"/>
    </visual>
  </link>
  <joint name="RWY" type="revolute">
    <parent link="Body_REP"/>
    <child link="Body_RWY"/>
    <origin xyz="-0.03 0 -0.052" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" velocity="1.5" effort="100"/>
  </joint>
  <link name="Body_RWP">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.295"/>
      <inertia ixx="0.000210802" ixy="0" ixz="0" iyy="0.000210802" iyz="0" izz="0.000180688"/>
    </inertial>
    <visual name="wrist">
      <origin xyz="0 0 0" rpy="1.570796327 0 0"/>
      <geometry><cylinder radius="0.035" length="0.07"/></geometry>
      <material name="joint"/>
    </visual>
  </link>
  <joint name="RWP" type="revolute">
    <parent link="Body_RWY"/>
    <child link="Body_RWP"/>
    <origin xyz="0 0 -0.2618" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14" upper="3.14" velocity="1.5" effort="100"/>
  </joint>
  <link name="Body_RWR">
    <inertial>
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <mass value="0.474"/>
      <inertia ixx="0.000364387" ixy="0" ixz="0" iyy="0.000364387" iyz="0" izz="0.000444375"/>
    </inertial>
    <visual name="palm">
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <geometry><box size="0.075 0.075 0.06"/></geometry>
      <material name="accent"/>
    </visual>
  </link>
  <joint name="RWR" type="revolute">
    <parent link="Body_RWP"/>
    <child link="Body_RWR"/>
    <origin xyz="0 0 -0.0275" rpy="0 0 -1.5707963"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" velocity="1.5" effort="100"/>
  </joint>
  <link name="Body_RF11">
    <inertial>
      <origin xyz="0 0 -0.021" rpy="0 0 0"/>
      <mass value="0.021"/>
      <inertia ixx="3.51225e-06" ixy="0" ixz="0" iyy="3.51225e-06" iyz="0" izz="8.505e-07"/>
    </inertial>
    <visual name="rf11_segment">
      <origin xyz="0 0 -0.021" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.042"/></geometry>
      <material name="joint"/>
    </visual>
  </link>
  <joint name="RF11" type="revolute">
    <parent link="Body_RWR"/>
    <child link="Body_RF11"/>
    <origin xyz="0.023 0.012 -0.0755" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="0.1" velocity="1.0" effort="10"/>
  </joint>
  <link name="Body_RF12">
    <inertial>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <mass value="0.012"/>
      <inertia ixx="1.143e-06" ixy="0" ixz="0" iyy="1.143e-06" iyz="0" izz="4.86e-07"/>
    </inertial>
    <visual name="rf12_segment">
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
  </link>
  <joint name="RF12" type="revolute">
    <parent link="Body_RF11"/>
    <child link="Body_RF12"/>
    <origin xyz="-0.002 0.0105 -0.042" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="0.1" velocity="1.0" effort="10"/>
  </joint>
  <link name="Body_RF13">
    <inertial>
      <origin xyz="0 0 -0.011" rpy="0 0 0"/>
      <mass value="0.016"/>
      <inertia ixx="9.69333e-07" ixy="0" ixz="0" iyy="9.69333e-07" iyz="0" izz="6.48e-07"/>
    </inertial>
    <visual name="rf13_segment">
      <origin xyz="0 0 -0.011" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.022"/></geometry>
      <material name="joint"/>
    </visual>
  </link>
  <joint name="RF13" type="revolute">
    <parent link="Body_RF12"/>
    <child link="Body_RF13"/>
    <origin xyz="-0.0014 0 -0.03" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="0.1" velocity="1.0" effort="10"/>
  </joint>
  <link name="Body_RF21">
    <inertial>
      <origin xyz="0 0 -0.021" rpy="0 0 0"/>
      <mass value="0.021"/>
      <inertia ixx="3.51225e-06" ixy="0" ixz="0" iyy="3.51225e-06" iyz="0" izz="8.505e-07"/>
    </inertial>
    <visual name="rf21_segment">
      <origin xyz="0 0 -0.021" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.042"/></geometry>
      <material name="joint"/>
    </visual>
  </link>
  <joint name="RF21" type="revolute">
    <parent link="Body_RWR"/>
    <child link="Body_RF21"/>
    <origin xyz="0.023 -0.033 -0.0755" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="0.1" velocity="1.0" effort="10"/>
  </joint>
  <link name="Body_RF22">
    <inertial>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <mass value="0.012"/>
      <inertia ixx="1.143e-06" ixy="0" ixz="0" iyy="1.143e-06" iyz="0" izz="4.86e-07"/>
    </inertial>
    <visual name="rf22_segment">
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
  </link>
  <joint name="RF22" type="revolute">
    <parent link="Body_RF21"/>
    <child link="Body_RF22"/>
    <origin xyz="-0.002 0.0105 -0.042" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="0.1" velocity="1.0" effort="10"/>
  </joint>
  <link name="Body_RF23">
    <inertial>
      <origin xyz="0 0 -0.011" rpy="0 0 0"/>
      <mass value="0.016"/>
      <inertia ixx="9.69333e-07" ixy="0" ixz="0" iyy="9.69333e-07" iyz="0" izz="6.48e-07"/>
    </inertial>
    <visual name="rf23_segment">
      <origin xyz="0 0 -0.011" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.022"/></geometry>
      <material name="joint"/>
    </visual>
  </link>
  <joint name="RF23" type="revolute">
    <parent link="Body_RF22"/>
    <child link="Body_RF23"/>
    <origin xyz="-0.0014 0 -0.03" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="0.1" velocity="1.0" effort="10"/>
  </joint>
  <link name="Body_RF31">
    <inertial>
      <origin xyz="0 0 -0.021" rpy="0 0 0"/>
      <mass value="0.021"/>
      <inertia ixx="3.51225e-06" ixy="0" ixz="0" iyy="3.51225e-06" iyz="0" izz="8.505e-07"/>
    </inertial>
    <visual name="rf31_segment">
      <origin xyz="0 0 -0.021" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.042"/></geometry>
      <material name="joint"/>
    </visual>
  </link>
  <joint name="RF31" type="revolute">
    <parent link="Body_RWR"/>
    <child link="Body_RF31"/>
    <origin xyz="-0.023 0.0105 -0.0755" rpy="0 0 -3.141592654"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5" upper="0.1" velocity="1.0" effort="10"/>
  </joint>
  <link name="Body_RF32">
    <inertial>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <mass value="0.012"/>
      <inertia ixx="1.143e-06" ixy="0" ixz="0" iyy="1.143e-06" iyz="0" izz="4.86e-07"/>
    </inertial>
    <visual name="rf32_segment">
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
  </link>
  <joint name="RF32" type="revolute">
    <parent link="Body_RF31"/>
    <child link="Body_RF32"/>
    <origin xyz="-0.002 0.0105 -0.042" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="0.1" velocity="1.0" effort="10"/>
  </joint>
  <link name="Body_RF33">
    <inertial>
      <origin xyz="0 0 -0.011" rpy="0 0 0"/>
      <mass value="0.016"/>
      <inertia ixx="9.69333e-07" ixy="0" ixz="0" iyy="9.69333e-07" iyz="0" izz="6.48e-07"/>
    </inertial>
    <visual name="rf33_segment">
      <origin xyz="0 0 -0.011" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.022"/></geometry>
      <material name="joint"/>
    </visual>
  </link>
  <joint name="RF33" type="revolute">
    <parent link="Body_RF32"/>
    <child link="Body_RF33"/>
    <origin xyz="-0.0014 0 -0.03" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="0.1" velocity="1.0" effort="10"/>
  </joint>
  <link name="tool"/>
  <joint name="tool_joint" type="fixed">
    <parent link="Body_RWR"/>
    <child link="tool"/>
    <origin xyz="0 0 -0.11" rpy="0 0 0"/>
  </joint>
</robot>
