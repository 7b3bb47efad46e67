"""Everything that makes one simulated vehicle: airframe, autopilot, place, sensors, link."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from gcs.sim.copter import CopterParams
from gcs.sim.estimate import DriftParams
from gcs.sim.lidar import LidarParams
from gcs.sim.plane import PlaneParams
from missions.airframe import Airframe
from missions.autopilot import FLOWN, Autopilot
from planning.errors import InputError


@dataclass(frozen=True)
class SimConfig:
    vehicle: Airframe = Airframe.COPTER
    autopilot: Autopilot = Autopilot.ARDUPILOT  # one of FLOWN
    home_map_m: tuple[float, float] | None = None  # None: a free spot near the map centre
    speedup: float = 1.0
    gps_denied: bool = False
    drift: DriftParams = field(default_factory=DriftParams)
    copter: CopterParams = field(default_factory=CopterParams)
    plane: PlaneParams = field(default_factory=PlaneParams)
    # as quiet a LiDAR as the thesis's: its flat roof measured 3.9 mm RMS (fig. 4.22), so its
    # 20 mm roughness limit judges roofs, not range noise (the accuracy benchmark uses 20 mm)
    lidar: LidarParams = field(default_factory=lambda: LidarParams(range_noise_m=0.005))
    lidar_clutter: bool = True
    files_dir: Path | None = None  # what FTP serves; None: a temporary directory
    ftp_bytes_per_s: float = 400_000.0
    rtl_altitude_m: float = 30.0
    auto_disarm_s: float = 2.0
    battery_minutes: float = 25.0
    gcs_failsafe_s: float | None = None  # None: off (ArduPilot's FS_GCS_ENABLE=0)
    # nobody holds the throttle stick: ArduCopter's pilot modes (LOITER, ALT_HOLD, POSHOLD,
    # ...) then descend and land, as they do in SITL, whose RC3 rests at its minimum
    throttle_stick_low: bool = True
    physics_step_s: float = 0.05
    seed: int = 0
    # ArduPlane 4.0 and older keep the fence as FENCE_POINTs and refuse it in the mission
    # protocol; ArduPilot 4.1+ and PX4 take it in the mission protocol (the default)
    legacy_fence: bool = False
    # ArduPilot before 4.0 keeps rally points as RALLY_POINTs (ArduPlane 4.0.7 SITL takes
    # them in the mission protocol)
    legacy_rally: bool = False
    # the release it answers AUTOPILOT_VERSION with; an ArduPilot older than 4.3 / 4.4
    # refuses the gimbal manager / IMAGE_START_CAPTURE items, as 4.0.7 SITL does
    firmware_version: tuple[int, int, int] = (4, 5, 7)
    # once it signs, take unsigned messages too, as ArduPilot does on SERIAL0 (its USB port)
    accepts_unsigned: bool = False

    def __post_init__(self) -> None:
        if self.vehicle not in set(Airframe):
            raise InputError(f"simulated vehicle must be copter or plane, got {self.vehicle!r}")
        object.__setattr__(self, "vehicle", Airframe(self.vehicle))  # a string from a file or a test
        if self.autopilot not in FLOWN:
            raise InputError(f"simulated autopilot must be ardupilot or px4, got {self.autopilot!r}")
        object.__setattr__(self, "autopilot", Autopilot(self.autopilot))  # a string from a file or a test
        if not 0.1 <= self.speedup <= 100:
            raise InputError(f"speed-up must be within 0.1..100, got {self.speedup}")
        if self.battery_minutes <= 0 or self.rtl_altitude_m <= 0:
            raise InputError("battery_minutes and rtl_altitude_m must be positive")
