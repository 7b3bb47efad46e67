"""What a flight mode does, whatever the firmware calls it: the few things a procedure and
the simulator's flight models must tell apart (fly the mission, follow guided targets,
hold, return, land, take off). ArduCopter's BRAKE, ArduPlane's LOITER and PX4's Hold are
all ``HOLD``. It lives on this floor because ``missions.procedures`` reads it from the
vehicle's state; ``gcs.flight_modes`` maps each firmware's modes onto it."""

from __future__ import annotations

import enum


class Behaviour(enum.StrEnum):
    UNKNOWN = ""  # no HEARTBEAT yet, or a mode number the firmware's table does not hold
    AUTO = "auto"
    GUIDED = "guided"
    HOLD = "hold"
    RTL = "rtl"
    LAND = "land"
    TAKEOFF = "takeoff"
