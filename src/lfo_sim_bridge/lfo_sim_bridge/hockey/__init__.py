"""The simulated air hockey cell: table, physics, rules of play, the arm's joint controller, camera, the person."""
