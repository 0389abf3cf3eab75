"""Recording and replaying rosbag2 bags (mcap) without the ros2 CLI, over rosbags."""
