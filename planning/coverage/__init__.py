"""Continuous-coverage planning for fixed-wing UAVs with gimbaled cameras (thesis ch. 2)."""
