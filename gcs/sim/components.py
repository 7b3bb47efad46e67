"""The MAVLink components a simulated vehicle answers as (besides its autopilot, 1)."""

from __future__ import annotations

from gcs.mavlink import LIDAR_COMPONENT, mavlink

CAMERA_COMPONENT = mavlink.MAV_COMP_ID_CAMERA  # 100: the gimbaled camera
__all__ = ["CAMERA_COMPONENT", "LIDAR_COMPONENT", "send_autopilot_version"]


def send_autopilot_version(mav, version: tuple[int, int, int]) -> None:
    """AUTOPILOT_VERSION as an autopilot answers MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES
    (flight_sw_version: major, minor, patch, and 255 for an official release)."""
    major, minor, patch = version
    sw = (major << 24) | (minor << 16) | (patch << 8) | 255
    caps = mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT | mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    caps |= mavlink.MAV_PROTOCOL_CAPABILITY_FTP | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE
    mav.autopilot_version_send(caps, sw, 0, 0, 0, b"\0" * 8, b"\0" * 8, b"\0" * 8, 0, 0, 0)
