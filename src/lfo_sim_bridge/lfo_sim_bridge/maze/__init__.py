"""The simulated marble maze cell: marble physics, motors and sensors, games, the demonstrator."""
