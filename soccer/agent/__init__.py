"""What an agent does with its percepts, never reading the simulator: the landmark map, tracking of
its own camera and velocity, the motion models, skills and team policies."""
