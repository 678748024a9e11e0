"""Joint kinematics from body poses (pure numpy)."""
