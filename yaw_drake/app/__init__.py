"""yaw_drake.app."""
