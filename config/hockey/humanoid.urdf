<?xml version="1.0"?>
<!--
  The hockey cell's humanoid: torso fixed at the hips to a pedestal behind the robot's end of the table,
  a pan-tilt head with the cell's camera, and the right arm (seven joints, human-sized) holding the paddle.

  One file for everything that needs the robot's geometry: hockey_sim loads it into MuJoCo (the arm as a
  dynamic body driven by its joint servos), arm_driver computes kinematics from it with pinocchio, and on a
  robot PC it feeds robot_state_publisher. Nothing else restates a link length or a joint limit.

  Frames (REP 103): the root link is `table`, the table's surface frame (origin at the surface centre,
  x towards the person's end, y to the robot's left, z up), so that every pose here is in the frame the
  rest of the cell uses. `paddle` is the centre of the paddle's (mallet's) bottom face; its z axis points
  up out of the table when the paddle is flat. `head_camera_optical` is the camera's optical frame
  (z forward, x right, y down).

  Limits: position (rad) and velocity (rad/s) are the joints'; effort is the servo's peak torque (N m).
  Acceleration limits are not part of URDF: config/hockey/joint_limits.yaml gives them (ros2_control's
  joint_limits format), with the same joint names.
-->
<robot name="hockey_humanoid">
  <material name="grey"><color rgba="0.5 0.5 0.55 1"/></material>
  <material name="skin"><color rgba="0.75 0.65 0.55 1"/></material>
  <material name="paddle_red"><color rgba="0.85 0.1 0.1 1"/></material>
  <link name="table">
  </link>
  <link name="pedestal">
    <inertial>
      <origin xyz="0 0 -0.4"/>
      <mass value="30.0"/>
      <inertia ixx="1.825" ixy="0" ixz="0" iyy="1.825" iyz="0" izz="0.45"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.4" rpy="0 0 0"/>
      <geometry><box size="0.3 0.3 0.8"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="table_to_pedestal" type="fixed">
    <parent link="table"/>
    <child link="pedestal"/>
    <origin xyz="-1.13 0 -0.05" rpy="0 0 0"/>
  </joint>
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.25"/>
      <mass value="20.0"/>
      <inertia ixx="0.632667" ixy="0" ixz="0" iyy="0.483333" iyz="0" izz="0.282667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.2 0.36 0.5"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="pelvis" type="fixed">
    <parent link="pedestal"/>
    <child link="torso"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="head_pan_link">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="0.5"/>
      <inertia ixx="0.000616667" ixy="0" ixz="0" iyy="0.000616667" iyz="0" izz="0.0004"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.1"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="head_pan" type="revolute">
    <parent link="torso"/>
    <child link="head_pan_link"/>
    <origin xyz="0.02 0 0.68" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2" upper="1.2" velocity="3.0" effort="10.0"/>
    <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="head_tilt_link">
    <inertial>
      <origin xyz="0.03 0 0.05"/>
      <mass value="2.0"/>
      <inertia ixx="0.0109333" ixy="0" ixz="0" iyy="0.0120667" iyz="0" izz="0.00966667"/>
    </inertial>
    <visual>
      <origin xyz="0.03 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.18 0.16 0.2"/></geometry>
      <material name="skin"/>
    </visual>
  </link>
  <joint name="head_tilt" type="revolute">
    <parent link="head_pan_link"/>
    <child link="head_tilt_link"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.3" upper="1.3" velocity="3.0" effort="10.0"/>
    <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="head_camera">
  </link>
  <joint name="head_camera_mount" type="fixed">
    <parent link="head_tilt_link"/>
    <child link="head_camera"/>
    <origin xyz="0.11 0 0.06" rpy="0 0 0"/>
  </joint>
  <link name="head_camera_optical">
  </link>
  <joint name="head_camera_optical_joint" type="fixed">
    <parent link="head_camera"/>
    <child link="head_camera_optical"/>
    <origin xyz="0 0 0" rpy="-1.570796 0 -1.570796"/>
  </joint>
  <link name="r_shoulder_pitch_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00018" ixy="0" ixz="0" iyy="0.00018" iyz="0" izz="0.00018"/>
    </inertial>
  </link>
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="r_shoulder_pitch_link"/>
    <origin xyz="0.04 -0.21 0.47" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="0.6" velocity="3.0" effort="60.0"/>
    <dynamics damping="1.0" friction="0.0"/>
  </joint>
  <link name="r_shoulder_roll_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00018" ixy="0" ixz="0" iyy="0.00018" iyz="0" izz="0.00018"/>
    </inertial>
  </link>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder_pitch_link"/>
    <child link="r_shoulder_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5" upper="1.0" velocity="3.0" effort="60.0"/>
    <dynamics damping="1.0" friction="0.0"/>
  </joint>
  <link name="r_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.16"/>
      <mass value="1.8"/>
      <inertia ixx="0.0162713" ixy="0" ixz="0" iyy="0.0162713" iyz="0" izz="0.0018225"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.16" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.32"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.16" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.32"/></geometry>
    </collision>
  </link>
  <joint name="r_shoulder_yaw" type="revolute">
    <parent link="r_shoulder_roll_link"/>
    <child link="r_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" velocity="3.5" effort="40.0"/>
    <dynamics damping="0.8" friction="0.0"/>
  </joint>
  <link name="r_forearm">
    <inertial>
      <origin xyz="0 0 -0.15"/>
      <mass value="1.1"/>
      <inertia ixx="0.00869" ixy="0" ixz="0" iyy="0.00869" iyz="0" izz="0.00088"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.3"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="r_elbow" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="0 0 -0.32" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="0.0" velocity="4.0" effort="30.0"/>
    <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="r_wrist_yaw_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="2.66667e-05" ixy="0" ixz="0" iyy="2.66667e-05" iyz="0" izz="2.66667e-05"/>
    </inertial>
  </link>
  <joint name="r_wrist_yaw" type="revolute">
    <parent link="r_forearm"/>
    <child link="r_wrist_yaw_link"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" velocity="5.0" effort="10.0"/>
    <dynamics damping="0.2" friction="0.0"/>
  </joint>
  <link name="r_wrist_pitch_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="2.66667e-05" ixy="0" ixz="0" iyy="2.66667e-05" iyz="0" izz="2.66667e-05"/>
    </inertial>
  </link>
  <joint name="r_wrist_pitch" type="revolute">
    <parent link="r_wrist_yaw_link"/>
    <child link="r_wrist_pitch_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" velocity="5.0" effort="10.0"/>
    <dynamics damping="0.2" friction="0.0"/>
  </joint>
  <link name="r_hand">
    <inertial>
      <origin xyz="0 0 -0.04"/>
      <mass value="0.35"/>
      <inertia ixx="0.000212917" ixy="0" ixz="0" iyy="0.000373333" iyz="0" izz="0.000212917"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <geometry><box size="0.08 0.03 0.08"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <geometry><box size="0.08 0.03 0.08"/></geometry>
    </collision>
  </link>
  <joint name="r_wrist_roll" type="revolute">
    <parent link="r_wrist_pitch_link"/>
    <child link="r_hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" velocity="5.0" effort="10.0"/>
    <dynamics damping="0.2" friction="0.0"/>
  </joint>
  <link name="paddle_handle">
    <inertial>
      <origin xyz="0 0 -0.025"/>
      <mass value="0.03"/>
      <inertia ixx="7.33e-06" ixy="0" ixz="0" iyy="7.33e-06" iyz="0" izz="2.16e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.05"/></geometry>
      <material name="paddle_red"/>
    </visual>
  </link>
  <joint name="hand_to_paddle_handle" type="fixed">
    <parent link="r_hand"/>
    <child link="paddle_handle"/>
    <origin xyz="-0.015 0 -0.05" rpy="0 1.570796 0"/>
  </joint>
  <link name="paddle">
    <inertial>
      <origin xyz="0 0 0.015"/>
      <mass value="0.12"/>
      <inertia ixx="7.85527e-05" ixy="0" ixz="0" iyy="7.85527e-05" iyz="0" izz="0.000139105"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04815" length="0.03"/></geometry>
      <material name="paddle_red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04815" length="0.03"/></geometry>
    </collision>
  </link>
  <joint name="paddle_handle_to_paddle" type="fixed">
    <parent link="paddle_handle"/>
    <child link="paddle"/>
    <origin xyz="0 0 -0.08" rpy="0 0 0"/>
  </joint>
</robot>
