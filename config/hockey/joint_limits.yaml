# Acceleration limits of the humanoid's joints (URDF has no place for them), in ros2_control's
# joint_limits format so that a robot PC's controllers read the same file. Position and velocity
# limits come from humanoid.urdf; a limit given here as well must not be wider than the URDF's.
joint_limits:
  head_pan: {has_acceleration_limits: true, max_acceleration: 20.0}
  head_tilt: {has_acceleration_limits: true, max_acceleration: 20.0}
  r_shoulder_pitch: {has_acceleration_limits: true, max_acceleration: 25.0}
  r_shoulder_roll: {has_acceleration_limits: true, max_acceleration: 25.0}
  r_shoulder_yaw: {has_acceleration_limits: true, max_acceleration: 30.0}
  r_elbow: {has_acceleration_limits: true, max_acceleration: 35.0}
  r_wrist_yaw: {has_acceleration_limits: true, max_acceleration: 50.0}
  r_wrist_pitch: {has_acceleration_limits: true, max_acceleration: 50.0}
  r_wrist_roll: {has_acceleration_limits: true, max_acceleration: 50.0}
