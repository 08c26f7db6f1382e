"""yaw_drake.bench."""
