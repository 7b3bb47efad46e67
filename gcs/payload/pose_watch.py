"""Where the vehicle truly is, beside where its autopilot believes it is.

ArduPilot SITL streams its physics' truth as SIMSTATE (4.0.7 sends it in the EXTRA1 group:
latitude, longitude and attitude; it has no altitude, and SIM_STATE is not sent) and its
estimate as LOCAL_POSITION_NED and ATTITUDE. The payload ray-casts the city from the
truth and writes what it saw in the believed frame, so it needs both, sampled together:
the drift between them is the transform the GCS's roof-contour match has to recover.

Heights: SITL's barometer is noiseless here (``SIM_BARO_RND 0`` in its defaults), so the
believed height above home stands for the true one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gcs.mavlink import mavlink
from gcs.sim.lidar import Drift
from planning.geo import LocalFrame, rotate_deg, wrap_deg


@dataclass(frozen=True)
class Pose:
    """One moment: the truth in the map frame and the belief in the vehicle's local ENU."""

    boot_ms: int  # the autopilot's clock (SITL time), from the ATTITUDE sent with SIMSTATE
    true_map_m: tuple[float, float, float]  # city frame: x east, y north, z up
    true_heading_deg: float
    local_enu_m: tuple[float, float, float]  # LOCAL_POSITION_NED as east, north, up
    local_heading_deg: float

    def as_dict(self) -> dict:
        """The pose as the payload's record writes it (``gcs.payload.rig`` reads it back)."""
        return {
            "boot_ms": self.boot_ms,
            "true_map_m": [round(v, 3) for v in self.true_map_m],
            "true_heading_deg": round(self.true_heading_deg, 2),
            "local_enu_m": [round(v, 3) for v in self.local_enu_m],
            "local_heading_deg": round(self.local_heading_deg, 2),
        }

    def drift(self) -> Drift:
        """The vehicle frame -> map transform at this moment (``Drift``'s convention):
        its yaw is how far the believed heading is from the true one."""
        yaw = wrap_deg(self.local_heading_deg - self.true_heading_deg)
        turned = rotate_deg(np.array(self.local_enu_m[:2]), yaw)[0]
        x, y = np.array(self.true_map_m[:2]) - turned
        return Drift(float(x), float(y), float(yaw))


class PoseWatch:
    """Reads the autopilot's messages (system ``system_id``, its component 1) as they come."""

    def __init__(self, map_frame: LocalFrame, home_map_m, system_id: int = 1) -> None:
        self.map_frame = map_frame
        self.home_m = np.asarray(home_map_m, float)
        self.system_id = system_id
        self.boot_ms = 0
        self.armed = False
        self.custom_mode: int | None = None
        self._true_xy: np.ndarray | None = None
        self._true_heading: float | None = None
        self._local: np.ndarray | None = None  # ENU
        self._local_heading: float | None = None
        self.global_position: tuple[float, float, float] | None = None  # believed lat, lon, alt AMSL

    def on_message(self, msg) -> str | None:
        """Take in one message; the kind of news it was ('truth', 'belief', 'heartbeat') or None."""
        if msg.get_srcSystem() != self.system_id or msg.get_srcComponent() != 1:
            return None
        kind = msg.get_type()
        if kind == "SIMSTATE":
            self._true_xy = self.map_frame.to_local(msg.lat / 1e7, msg.lng / 1e7, 0.0)[:2]
            self._true_heading = math.degrees(msg.yaw) % 360
            return "truth"
        if kind == "ATTITUDE":
            self.boot_ms = int(msg.time_boot_ms)
            self._local_heading = math.degrees(msg.yaw) % 360
            return "belief"
        if kind == "LOCAL_POSITION_NED":
            self._local = np.array([msg.y, msg.x, -msg.z], float)
            return "belief"
        if kind == "GLOBAL_POSITION_INT":
            self.global_position = (msg.lat / 1e7, msg.lon / 1e7, msg.alt / 1000.0)
            return "belief"
        if kind == "HEARTBEAT":
            self.armed = bool(msg.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED)
            self.custom_mode = int(msg.custom_mode)
            return "heartbeat"
        return None

    @property
    def truth_xy(self) -> np.ndarray | None:
        return None if self._true_xy is None else self._true_xy.copy()

    @property
    def true_heading_deg(self) -> float | None:
        return self._true_heading

    @property
    def local_heading_deg(self) -> float | None:
        """The heading the autopilot believes (ATTITUDE)."""
        return self._local_heading

    @property
    def heading_error_deg(self) -> float | None:
        """Believed minus true heading, once both are known."""
        if self._true_heading is None or self._local_heading is None:
            return None
        return wrap_deg(self._local_heading - self._true_heading)

    @property
    def height_m(self) -> float:
        """Above home, as the autopilot believes it (0 before its first local position)."""
        return float(self._local[2]) if self._local is not None else 0.0

    def pose(self) -> Pose | None:
        """Truth and belief now, or None until both have arrived."""
        if self._true_xy is None or self._local is None or self._local_heading is None:
            return None
        z = float(self.home_m[2] + self._local[2])
        return Pose(
            self.boot_ms,
            (float(self._true_xy[0]), float(self._true_xy[1]), z),
            float(self._true_heading),
            (float(self._local[0]), float(self._local[1]), float(self._local[2])),
            float(self._local_heading),
        )
