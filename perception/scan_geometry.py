"""Where and how a scan was taken, in the cloud's own frame: what the LiDAR could have seen.

The vehicle knows its position and heading in its own (drifted) frame, and its scanner's
field of regard: a downward fan across the track, nodded ±``tilt_max_deg`` along it, out
to ``range_max_m``. With that, a roof edge at the limit of the field of regard is known to
be the scan's limit and not the roof's. Scans taken from one spot at several headings
(a hovering vehicle turns and scans again: the fan's strip turns with it) merge into one
cloud whose field of regard is the union of the sweeps (``merged``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from planning.errors import InputError

# how far apart the sensor may be between scans that merge into one: a hover holds
# position to a metre or so, and the checks read rays from one sensor position
MERGE_APART_MAX_M = 1.0


@dataclass(frozen=True)
class ScanGeometry:
    sensor_xyz: tuple[float, float, float]
    yaw_deg: float | None = None  # heading in the cloud's frame; None when not known
    tilt_max_deg: float = 40.0
    range_max_m: float = 30.0
    # more sweeps from the same spot at other headings, merged into the one cloud
    also_yaw_deg: tuple[float, ...] = ()

    @classmethod
    def of(cls, sensor) -> ScanGeometry | None:
        """Accept a geometry, a bare (x, y, z) sensor position, or None."""
        if sensor is None or isinstance(sensor, ScanGeometry):
            return sensor
        x, y, z = (float(v) for v in np.asarray(sensor, float)[:3])
        return cls((x, y, z))

    @staticmethod
    def merged(geometries: list[ScanGeometry]) -> ScanGeometry:
        """One geometry for scans from the same spot at different headings, their clouds
        concatenated: the mean sensor position, every sweep's heading."""
        if not geometries:
            raise InputError("no scans to merge")
        pos = np.array([g.sensor_xyz for g in geometries], float)
        apart = float(np.max(np.linalg.norm(pos - pos.mean(axis=0), axis=1)))
        if apart > MERGE_APART_MAX_M:
            raise InputError(
                f"the scans to merge were taken {apart:.1f} m from their mean position "
                f"(at most {MERGE_APART_MAX_M:g} m): the vehicle moved between them"
            )
        if len({(g.tilt_max_deg, g.range_max_m) for g in geometries}) > 1:
            raise InputError("the scans to merge were taken with different tilt ranges or maximum ranges")
        yaws = [y for g in geometries for y in (g.yaw_deg, *g.also_yaw_deg)]
        known = None not in yaws
        first = geometries[0]
        return replace(
            first,
            sensor_xyz=tuple(float(v) for v in pos.mean(axis=0)),
            yaw_deg=yaws[0] if known else None,
            also_yaw_deg=tuple(yaws[1:]) if known else (),
        )

    @property
    def xy(self) -> np.ndarray:
        return np.asarray(self.sensor_xyz[:2], float)

    def covers(self, xyz: np.ndarray, margin_m: float = 0.0) -> np.ndarray:
        """True for (N, 3) points some beam of the scan pointed at, within range less ``margin_m``."""
        d = np.asarray(xyz, float) - np.asarray(self.sensor_xyz, float)
        ok = np.linalg.norm(d, axis=1) < self.range_max_m - margin_m
        if self.yaw_deg is None:
            return ok
        down = -d[:, 2]
        swept = np.zeros(len(d), bool)
        for yaw in (self.yaw_deg, *self.also_yaw_deg):
            h = np.radians(yaw)
            along = d[:, 0] * np.cos(h) + d[:, 1] * np.sin(h)
            swept |= np.degrees(np.arctan2(np.abs(along), np.maximum(down, 1e-9))) <= self.tilt_max_deg
        return ok & (down > 0) & swept
