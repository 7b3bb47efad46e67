"""Where the vehicle says it is, from EXTENDED_SYS_STATE's ``landed_state``
(MAV_LANDED_STATE without its prefix). ``UNDEFINED`` until the vehicle sends one (a firmware may
never send it), so a procedure reads ``UNDEFINED`` as on the ground."""

from __future__ import annotations

import enum

from missions.mavlink_enums import mavlink


class LandedState(enum.StrEnum):
    UNDEFINED = "UNDEFINED"
    ON_GROUND = "ON_GROUND"
    IN_AIR = "IN_AIR"
    TAKEOFF = "TAKEOFF"
    LANDING = "LANDING"

    @classmethod
    def from_wire(cls, value: int) -> LandedState:
        """A MAV_LANDED_STATE number; one this list does not hold reads as UNDEFINED."""
        entry = mavlink.enums["MAV_LANDED_STATE"].get(value)
        name = entry.name.removeprefix("MAV_LANDED_STATE_") if entry is not None else ""
        return cls.__members__.get(name, cls.UNDEFINED)
