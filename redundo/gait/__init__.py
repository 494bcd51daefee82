"""The gait: terrain, contact schedules and feet trajectories (the paper's "high-level
gait planner", which it takes as given)."""
