"""The built-in simulated vehicle: autopilot, flight model, LiDAR, and their MAVLink servers."""
