"""The simulated air hockey cell: table physics, rules, the arm's joint controller, the head camera, the person."""
