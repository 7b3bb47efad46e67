"""The MAVLink dialect every part of the GCS speaks: MAVLink 2, ardupilotmega (a superset of common).

Import ``mavutil`` and ``mavlink`` from here, never directly, so that MAVLink 2 is
selected before pymavlink builds its first connection.
"""

from __future__ import annotations

import os

os.environ.setdefault("MAVLINK20", "1")

from pymavlink import mavutil

mavutil.set_dialect("ardupilotmega")
mavlink = mavutil.mavlink

GCS_SYSTEM_ID = 255
GCS_COMPONENT_ID = mavlink.MAV_COMP_ID_MISSIONPLANNER  # 190
# the tilting 2D LiDAR, a camera to MAVLink (101): the simulator's and the payload riding
# along SITL; a real one names its own
LIDAR_COMPONENT = mavlink.MAV_COMP_ID_CAMERA2


def enum_name(enum: str, value: int) -> str:
    """``MAV_MISSION_RESULT`` 13 -> ``"MAV_MISSION_INVALID_SEQUENCE"`` (or the number)."""
    entry = mavlink.enums.get(enum, {}).get(int(value))
    return entry.name if entry is not None else f"{enum}({value})"


def enum_description(enum: str, value: int) -> str:
    entry = mavlink.enums.get(enum, {}).get(int(value))
    if entry is None:
        return f"unknown {enum} {value}"
    text = (entry.description or "").strip().rstrip(".")
    return f"{entry.name}: {text}" if text else entry.name


def message_id(packet: bytes) -> int | None:
    """The message id of a raw MAVLink 1 or 2 packet (None for anything else)."""
    if len(packet) >= 10 and packet[0] == 0xFD:
        return int.from_bytes(packet[7:10], "little")
    if len(packet) >= 6 and packet[0] == 0xFE:
        return packet[5]
    return None
