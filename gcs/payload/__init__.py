"""A payload that rides along a real autopilot (ArduPilot SITL): the LiDAR as its own
MAVLink component, and the drifting position source that makes the autopilot's frame
GPS-denied. ``gcs.payload.rig`` starts SITL and the payload together."""
