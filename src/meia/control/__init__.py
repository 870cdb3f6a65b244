"""Everything that drives the robot: navigation on the robot's own map, exploration, skills, plan execution."""
