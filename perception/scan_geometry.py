"""Where and how a scan was taken, in the cloud's own frame: what the LiDAR could have seen.

The vehicle knows its position and heading in its own (drifted) frame, and its scanner's
field of regard: a downward fan across the track, nodded ±``tilt_max_deg`` along it, out
to ``range_max_m``. With that, a roof edge at the limit of the field of regard is known to
be the scan's limit and not the roof's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ScanGeometry:
    sensor_xyz: tuple[float, float, float]
    yaw_deg: float | None = None  # heading in the cloud's frame; None when not known
    tilt_max_deg: float = 40.0
    range_max_m: float = 30.0

    @classmethod
    def of(cls, sensor) -> ScanGeometry | None:
        """Accept a geometry, a bare (x, y, z) sensor position, or None."""
        if sensor is None or isinstance(sensor, ScanGeometry):
            return sensor
        x, y, z = (float(v) for v in np.asarray(sensor, float)[:3])
        return cls((x, y, z))

    @property
    def xy(self) -> np.ndarray:
        return np.asarray(self.sensor_xyz[:2], float)

    def covers(self, xyz: np.ndarray, margin_m: float = 0.0) -> np.ndarray:
        """True for (N, 3) points some beam of the scan pointed at, within range less ``margin_m``."""
        d = np.asarray(xyz, float) - np.asarray(self.sensor_xyz, float)
        ok = np.linalg.norm(d, axis=1) < self.range_max_m - margin_m
        if self.yaw_deg is not None:
            h = np.radians(self.yaw_deg)
            along = d[:, 0] * np.cos(h) + d[:, 1] * np.sin(h)
            down = -d[:, 2]
            ok &= (down > 0) & (
                np.degrees(np.arctan2(np.abs(along), np.maximum(down, 1e-9))) <= self.tilt_max_deg
            )
        return ok
