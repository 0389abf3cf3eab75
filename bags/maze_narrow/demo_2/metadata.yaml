rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    description: lfo_sim_bridge maze demonstrator, layout narrow, plan 'steady' 
      (long way along the walls), seed 2
    origin: scripted demonstrator (simulation)
  duration:
    nanoseconds: 41275000000
  files:
  - duration:
      nanoseconds: 41275000000
    message_count: 21786
    path: demo_2.mcap
    starting_time:
      nanoseconds_since_epoch: 1404166667
  message_count: 21786
  relative_file_paths:
  - demo_2.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1404166667
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 2
    topic_metadata:
      name: /maze/game_events
      offered_qos_profiles: []
      serialization_format: cdr
      type: std_msgs/msg/String
      type_description_hash: 
        RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18
  - message_count: 9836
    topic_metadata:
      name: /maze/joint_states
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: 
        RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
  - message_count: 9836
    topic_metadata:
      name: /maze/knobs
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: 
        RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
  - message_count: 1
    topic_metadata:
      name: /scene/markers
      offered_qos_profiles: []
      serialization_format: cdr
      type: visualization_msgs/msg/MarkerArray
      type_description_hash: 
        RIHS01_86cb8800b6fb05b5eff1abd7a56f62a5641d3ae9a1c29e78e67e704f1d067dcf
  - message_count: 13
    topic_metadata:
      name: /sim/demonstrator/intent
      offered_qos_profiles: []
      serialization_format: cdr
      type: std_msgs/msg/String
      type_description_hash: 
        RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18
  - message_count: 2098
    topic_metadata:
      name: /vision/marble
      offered_qos_profiles: []
      serialization_format: cdr
      type: nav_msgs/msg/Odometry
      type_description_hash: 
        RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0
  version: 9
