"""Local planning frame: WGS84 (or a projected CRS) <-> local ENU metres, through pyproj.

Planning works in metres, x east, y north, z up, anchored at an origin near the map
centre. The horizontal mapping is pyproj's azimuthal equidistant projection centred on
the origin: distances and bearings from the origin are exact, and within a city-sized
extent (a few km) it agrees with a true tangent-plane ENU to millimetres horizontally.
Heights pass through unchanged (metres above the origin's altitude), which is what map
heights and the autopilot's flat-earth local frame both mean; a tangent plane would bend
them by Earth's curvature (8 cm at 1 km), which no map height is accurate to.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pyproj import CRS, Transformer
from pyproj.exceptions import CRSError

from planning.errors import InputError


@dataclass(frozen=True)
class LocalFrame:
    """A local ENU frame anchored at (``origin_lat_deg``, ``origin_lon_deg``, ``origin_alt_m``)."""

    origin_lat_deg: float
    origin_lon_deg: float
    origin_alt_m: float = 0.0
    _to_local: Transformer = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not (-90.0 <= self.origin_lat_deg <= 90.0 and -180.0 <= self.origin_lon_deg <= 180.0):
            raise InputError(
                f"frame origin ({self.origin_lat_deg}, {self.origin_lon_deg}) is not a valid "
                "latitude/longitude in degrees"
            )
        local = CRS.from_proj4(
            f"+proj=aeqd +lat_0={self.origin_lat_deg!r} +lon_0={self.origin_lon_deg!r} "
            "+x_0=0 +y_0=0 +datum=WGS84 +units=m +no_defs"
        )
        object.__setattr__(self, "_to_local", Transformer.from_crs(4326, local, always_xy=True))

    def to_local(self, lat_deg, lon_deg, alt_m=None) -> np.ndarray:
        """WGS84 degrees (and metres of altitude) -> local (x, y, z) metres, shape (..., 3)."""
        lat = np.asarray(lat_deg, dtype=float)
        lon = np.asarray(lon_deg, dtype=float)
        alt = np.zeros_like(lat) if alt_m is None else np.asarray(alt_m, dtype=float)
        x, y = self._to_local.transform(lon, lat)
        return np.stack(np.broadcast_arrays(x, y, alt - self.origin_alt_m), axis=-1)

    def to_geodetic(self, xyz_m) -> np.ndarray:
        """Local (x, y[, z]) metres -> (lat_deg, lon_deg, alt_m), shape (..., 3)."""
        xyz = np.asarray(xyz_m, dtype=float)
        z = xyz[..., 2] if xyz.shape[-1] > 2 else np.zeros(xyz.shape[:-1])
        lon, lat = self._to_local.transform(xyz[..., 0], xyz[..., 1], direction="INVERSE")
        return np.stack(np.broadcast_arrays(lat, lon, z + self.origin_alt_m), axis=-1)

    def as_dict(self) -> dict[str, float]:
        return {
            "origin_lat_deg": self.origin_lat_deg,
            "origin_lon_deg": self.origin_lon_deg,
            "origin_alt_m": self.origin_alt_m,
        }


class ProjectedToLocal:
    """Maps coordinates of a projected CRS (e.g. ``EPSG:28992``) into a ``LocalFrame``.

    The local frame is anchored at true north, so grid convergence of the projected CRS
    (0.81 degrees in Delft for RD New, by pyproj's meridian convergence) is removed rather than silently kept.
    """

    def __init__(self, crs: str, frame: LocalFrame | None = None, centre_xy=None) -> None:
        try:
            self.crs = CRS.from_user_input(crs)
        except CRSError:
            raise InputError(f"unknown coordinate reference system {crs!r}") from None
        if self.crs.is_geographic:
            raise InputError(f"{crs!r} is geographic; give a projected CRS such as EPSG:28992")
        self._to_wgs84 = Transformer.from_crs(self.crs, 4326, always_xy=True)
        if frame is None:
            if centre_xy is None:
                raise InputError("a projected map needs a frame or a centre to anchor it")
            lon, lat = self._to_wgs84.transform(float(centre_xy[0]), float(centre_xy[1]))
            frame = LocalFrame(lat, lon)
        self.frame = frame

    def to_local(self, x, y, z=None) -> np.ndarray:
        lon, lat = self._to_wgs84.transform(np.asarray(x, float), np.asarray(y, float))
        return self.frame.to_local(lat, lon, z)

    def from_local(self, xyz_m) -> np.ndarray:
        """Local metres -> (x, y, z) in the projected CRS."""
        geo = self.frame.to_geodetic(xyz_m)
        x, y = self._to_wgs84.transform(geo[..., 1], geo[..., 0], direction="INVERSE")
        return np.stack([x, y, geo[..., 2]], axis=-1)


def wrap_deg(a):
    """An angle (or array of them) in degrees brought into [-180, 180): ``abs(wrap_deg(a - b))``
    is how far apart two headings are."""
    return (a + 180.0) % 360.0 - 180.0


def rotate_deg(xy, yaw_deg: float) -> np.ndarray:
    """(N, 2) points turned counter-clockwise (east towards north) by ``yaw_deg``."""
    xy = np.atleast_2d(np.asarray(xy, float))
    c, s = np.cos(np.radians(yaw_deg)), np.sin(np.radians(yaw_deg))
    return np.column_stack([c * xy[:, 0] - s * xy[:, 1], s * xy[:, 0] + c * xy[:, 1]])
