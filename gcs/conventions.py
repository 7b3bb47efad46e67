"""Which autopilot is on the other end, and what it does differently on the wire.

QGroundControl and MAVProxy keep one table of firmware quirks instead of ``if px4``
scattered through the protocols; so does Vantage. ``Autopilot`` names the firmware family
(from the HEARTBEAT's ``autopilot`` field); ``Conventions`` holds what the mission
protocol must know about it. Each line of ``Conventions`` was checked against a real
autopilot: ArduCopter and ArduPlane 4.0.7 SITL (``gcs.sitl``) and MAVSDK's vehicle-side
server (PX4's conventions); docs/sitl.md's "checked against SITL" table lists them.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

from gcs.mavlink import mavlink
from missions.autopilot import Autopilot


def float32(value: float) -> float:
    """``value`` as a MAVLink float field carries it."""
    return struct.unpack("<f", struct.pack("<f", value))[0]


def centimetres_truncated(value_m: float) -> float:
    """An altitude as ArduPilot stores it: the float32 on the wire times 100 in float32,
    cast to an int32 of centimetres (C's cast truncates toward zero). So 40.19 m (float32
    40.189999) is stored as 40.18 m, while 55.55 m (55.549999, times 100 rounds to 5555.0
    in float32) stays 55.55 m, as ArduPlane 4.0.7 SITL returns them."""
    return math.trunc(float32(float32(value_m) * 100.0)) / 100.0


@dataclass(frozen=True)
class Conventions:
    """What one firmware family does differently in the mission protocol."""

    autopilot: Autopilot
    # seq 0 of the flight plan is the vehicle's home: whatever is uploaded there, the
    # vehicle keeps (and returns) its own, so it is sent but never compared
    home_at_seq0: bool
    # altitudes kept as int32 centimetres (truncated), parameters as float32, NaN as 0
    stores_rounded: bool
    # NaN in a parameter means "unchanged / current" (MAVLink's convention). ArduPilot 4.0.7
    # SITL traps floating-point exceptions and dies on NaN: ArduCopter on a NAV_TAKEOFF
    # command with NaN params, ArduPlane on a mission item with a NaN yaw. ArduPilot reads
    # 0 there as the default (and stores a NaN as 0 anyway), so commands and items get 0
    takes_nan: bool
    # MAV_CMD_NAV_LAND_LOCAL is carried out (ArduCopter 4.0.7 answers UNSUPPORTED; a
    # landing at a local point is then flown over in GUIDED and finished in LAND mode)
    lands_at_local_point: bool

    @classmethod
    def of(cls, autopilot: Autopilot | str) -> Conventions:
        autopilot = Autopilot(autopilot)
        ardupilot = autopilot is Autopilot.ARDUPILOT
        return cls(
            autopilot,
            home_at_seq0=ardupilot,
            stores_rounded=ardupilot,
            takes_nan=not ardupilot,
            lands_at_local_point=not ardupilot,
        )

    @property
    def first_item(self) -> int:
        """The seq of the first item flown (ArduPilot's home holds seq 0)."""
        return 1 if self.home_at_seq0 else 0

    def drops_z(self, command: int) -> bool:
        """Whether the vehicle keeps no param 7 for ``command``: ArduPilot stores only the
        angles of DO_MOUNT_CONTROL and returns 0 for its mount mode (4.0.7 SITL)."""
        return self.stores_rounded and command == mavlink.MAV_CMD_DO_MOUNT_CONTROL

    def z_tolerance_m(self) -> float:
        # centimetre truncation loses up to 1 cm, float32 a few micrometres more
        return 0.0101 if self.stores_rounded else 1e-4

    def param_tolerance(self, value: float) -> float:
        # float32 keeps 24 bits; ArduPilot packs some params into smaller integers (a
        # waypoint's hold time in whole seconds, a loiter radius in metres), hence 1 %
        return 0.011 * max(1.0, abs(value)) if self.stores_rounded else 1e-5 * max(1.0, abs(value))
