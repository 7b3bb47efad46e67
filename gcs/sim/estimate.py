"""What the simulated vehicle believes about where it is, and how that differs from truth.

Truth lives in the map frame M (the city's local ENU). The vehicle's local frame L has
its origin where it started (home) and, in GPS-denied flight, an unknown offset and
heading error, as a visual-odometry estimate would: p_M = R(yaw_err) p_L + home + offset.
LOCAL_POSITION_NED is L. The global position it publishes is the estimate, not truth:
with GPS it is true; GPS-denied it exists only once a GCS sets the EKF origin
(SET_GPS_GLOBAL_ORIGIN), and is then that origin plus L, so it carries the drift.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gcs.sim.lidar import Drift
from planning.geo import LocalFrame, rotate_deg


@dataclass(frozen=True)
class DriftParams:
    """GPS-denied error of the vehicle's frame; drawn from ``seed`` within these bounds."""

    offset_max_m: float = 6.0
    yaw_max_deg: float = 8.0
    seed: int = 0

    def draw(self) -> tuple[float, float, float]:
        rng = np.random.default_rng(self.seed)
        angle, r = rng.uniform(0, 2 * np.pi), rng.uniform(0.5, 1.0) * self.offset_max_m
        yaw = rng.uniform(0.4, 1.0) * self.yaw_max_deg * rng.choice([-1.0, 1.0])
        return r * np.cos(angle), r * np.sin(angle), yaw


class Estimate:
    def __init__(
        self, map_frame: LocalFrame, home_map_m, gps_denied: bool = False, drift: DriftParams | None = None
    ) -> None:
        self.map_frame = map_frame
        self.home_m = np.asarray(home_map_m, float)
        self.gps_denied = gps_denied
        dx, dy, yaw = (drift or DriftParams()).draw() if gps_denied else (0.0, 0.0, 0.0)
        self.drift = Drift(float(self.home_m[0] + dx), float(self.home_m[1] + dy), float(yaw))
        self.origin: LocalFrame | None = None
        if not gps_denied:
            lat, lon, alt = map_frame.to_geodetic(self.home_m)
            self.origin = LocalFrame(float(lat), float(lon), float(alt))

    @classmethod
    def observed(cls, map_frame: LocalFrame, home_map_m, drift: Drift) -> Estimate:
        """A belief measured rather than drawn: the payload riding along SITL compares the
        autopilot's estimate with SITL's truth and scans in the frame it finds."""
        estimate = cls(map_frame, home_map_m)
        estimate.drift = drift
        return estimate

    # --- map <-> the vehicle's local frame ----------------------------------------------
    def local_from_map(self, p_map) -> np.ndarray:
        p = np.atleast_2d(np.asarray(p_map, float))
        out = self.drift.to_vehicle(p)
        out[:, 2] -= self.home_m[2]
        return out[0] if np.ndim(p_map) == 1 else out

    def map_from_local(self, p_local) -> np.ndarray:
        p = np.atleast_2d(np.asarray(p_local, float))
        out = self.drift.to_map(p)
        out[:, 2] += self.home_m[2]
        return out[0] if np.ndim(p_local) == 1 else out

    def local_heading_deg(self, map_heading_deg: float) -> float:
        """A compass heading in L (the frame turned by yaw_err counter-clockwise)."""
        return (map_heading_deg + self.drift.yaw_deg) % 360

    def map_heading_deg(self, local_heading_deg: float) -> float:
        return (local_heading_deg - self.drift.yaw_deg) % 360

    def local_vector(self, v_map) -> np.ndarray:
        v = np.asarray(v_map, float)
        xy = rotate_deg(v[None, :2], -self.drift.yaw_deg)[0]
        return np.array([xy[0], xy[1], v[2]])

    # --- the global position it believes --------------------------------------------------
    def set_origin(self, lat_deg: float, lon_deg: float, alt_m: float) -> None:
        self.origin = LocalFrame(lat_deg, lon_deg, alt_m)

    def global_from_map(self, p_map) -> tuple[float, float, float] | None:
        """(lat, lon, alt AMSL) the vehicle would report, or None without an origin."""
        if not self.gps_denied:
            lat, lon, alt = self.map_frame.to_geodetic(np.asarray(p_map, float))
            return float(lat), float(lon), float(alt)
        if self.origin is None:
            return None
        lat, lon, alt = self.origin.to_geodetic(self.local_from_map(p_map))
        return float(lat), float(lon), float(alt)

    def map_from_global(self, lat_deg: float, lon_deg: float, alt_amsl_m: float) -> np.ndarray | None:
        """Where the vehicle will actually go when told (lat, lon, alt)."""
        if not self.gps_denied:
            return self.map_frame.to_local(lat_deg, lon_deg, alt_amsl_m)
        if self.origin is None:
            return None
        return self.map_from_local(self.origin.to_local(lat_deg, lon_deg, alt_amsl_m))

    @property
    def home_amsl_m(self) -> float:
        return float(self.map_frame.origin_alt_m + self.home_m[2])
