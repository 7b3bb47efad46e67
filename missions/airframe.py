"""What kind of aircraft a vehicle is: the vocabulary the simulator's config, a QGC plan's
``vehicleType`` and the procedures share (a multicopter hovers and lands in place; a
fixed-wing loiters and needs a runway or a landing pattern)."""

from __future__ import annotations

import enum

from missions.mavlink_enums import mavlink


class Airframe(enum.StrEnum):
    COPTER = "copter"
    PLANE = "plane"

    @property
    def mav_type(self) -> int:
        """The HEARTBEAT's ``type`` field (and a QGC plan's ``vehicleType``)."""
        return {Airframe.COPTER: mavlink.MAV_TYPE_QUADROTOR, Airframe.PLANE: mavlink.MAV_TYPE_FIXED_WING}[
            self
        ]
