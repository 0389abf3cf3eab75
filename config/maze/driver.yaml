# The maze driver on the simulated motor board. On the real cell set port to the board's device
# (e.g. /dev/ttyACM0) and level with `ros2 service call /maze_driver/level std_srvs/srv/Trigger`.
maze_driver:
  ros__parameters:
    port: /tmp/lfo_maze_board
    mode: teleop               # takes effect once levelled
    level_on_start: true       # the simulated board may move at start-up; never set this on a robot unattended
    max_tilt: 0.06
    max_rate: 0.5
    command_timeout_s: 0.1
    link_timeout_s: 0.1
    link_priority: 40          # SCHED_FIFO for the thread answering the board: no lost link beside CPU-bound processes
