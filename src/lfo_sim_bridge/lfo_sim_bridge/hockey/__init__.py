"""The simulated air hockey cell: table physics, rules, the humanoid's joint controller, camera, the person."""
