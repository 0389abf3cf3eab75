# The simulated air hockey cell: the shipped table, the scripted person at the far end, real time.
# `scripts/hockey_play.py` and the tests run it in synchronous time (deterministic for the seed, as fast
# as the graph answers); then give arm_driver a link_timeout_s longer than any pause of the machine.
hockey_sim:
  ros__parameters:
    urdf: hockey/humanoid.urdf
    vision: hockey/vision.yaml               # the markers are drawn where the tracker expects them
    camera_calibration: hockey/camera.yaml
    seed: 0
    time_mode: real_time
    real_time_factor: 1.0
    controller_address: udp://127.0.0.1:7600 # config/hockey/arm_driver.yaml's address
    arm_enable_service: /arm_driver/enable   # the operator enables the arm once the driver answers
    person: true
    first_server: person
    serve_delay_s: 1.0
    image_noise: 2.0
