"""yaw_drake.model."""
