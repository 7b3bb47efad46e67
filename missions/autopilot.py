"""Which autopilot family a vehicle runs: the vocabulary every floor from the mission files
up shares (a QGC plan's ``firmwareType``, a procedure's mode names, the link's
conventions). It lives here, the lowest floor that needs it; ``gcs.conventions`` holds
what each family does differently on the wire."""

from __future__ import annotations

import enum

from missions.mavlink_enums import mavlink


class Autopilot(enum.StrEnum):
    ARDUPILOT = "ardupilot"
    PX4 = "px4"
    OTHER = "other"

    @classmethod
    def from_heartbeat(cls, autopilot_field: int) -> Autopilot:
        if autopilot_field == mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA:
            return cls.ARDUPILOT
        if autopilot_field == mavlink.MAV_AUTOPILOT_PX4:
            return cls.PX4
        return cls.OTHER

    @property
    def heartbeat_id(self) -> int:
        """The HEARTBEAT's ``autopilot`` field (and a QGC plan's ``firmwareType``)."""
        return {
            Autopilot.ARDUPILOT: mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA,
            Autopilot.PX4: mavlink.MAV_AUTOPILOT_PX4,
        }.get(self, mavlink.MAV_AUTOPILOT_GENERIC)


# the families a simulator, a forced convention or a file can be made for
FLOWN = (Autopilot.ARDUPILOT, Autopilot.PX4)
