"""The MAVLink components a simulated vehicle answers as (besides its autopilot, 1)."""

from __future__ import annotations

from gcs.mavlink import mavlink

CAMERA_COMPONENT = mavlink.MAV_COMP_ID_CAMERA  # 100: the gimbaled camera
LIDAR_COMPONENT = mavlink.MAV_COMP_ID_CAMERA2  # 101: the tilting 2D LiDAR, a camera to MAVLink
