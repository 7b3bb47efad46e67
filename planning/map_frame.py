"""The frame a user's map coordinates are in, and the way between it and the local frame.

Planning and the landing check work in the city's local ENU frame (``LocalFrame``:
metres east and north of an origin, true north). A user writes positions in the map's
own projected CRS when the map has one (EPSG:28992 for the Dutch data), or else in that
local frame; whatever a command takes in, it prints back in the same frame, headings
against that frame's north (grid north for a projected CRS: it differs from true north
by the meridian convergence).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from pyproj import CRS

from planning.geo import LocalFrame, ProjectedToLocal


@dataclass(frozen=True)
class MapFrame:
    local: LocalFrame
    crs: str | None = None  # a projected CRS; None: the local frame itself

    @classmethod
    def of(cls, city) -> MapFrame:
        return cls(city.frame, city.report.source_crs)

    @cached_property
    def _projected(self) -> ProjectedToLocal | None:
        return ProjectedToLocal(self.crs, frame=self.local) if self.crs else None

    def to_local(self, xy) -> np.ndarray:
        """(N, 2) map coordinates -> local metres."""
        xy = np.atleast_2d(np.asarray(xy, float))[:, :2]
        projected = self._projected
        return projected.to_local(xy[:, 0], xy[:, 1])[:, :2] if projected else xy.copy()

    def from_local(self, xy) -> np.ndarray:
        """(N, 2) local metres -> map coordinates."""
        xy = np.atleast_2d(np.asarray(xy, float))[:, :2]
        projected = self._projected
        if projected is None:
            return xy.copy()
        return projected.from_local(np.column_stack([xy, np.zeros(len(xy))]))[:, :2]

    @property
    def crs_name(self) -> str | None:
        """The CRS as its authority names it (``EPSG:28992``), however the file spelled it."""
        if not self.crs:
            return None
        authority = CRS.from_user_input(self.crs).to_authority()
        return f"{authority[0]}:{authority[1]}" if authority else self.crs

    @property
    def name(self) -> str:
        return self.crs_name or "the map's local frame"

    def describe(self) -> str:
        if self.crs:
            return f"{self.crs_name}, headings from grid north"
        o = self.local
        return (
            f"the map's local frame: metres east and north of {o.origin_lat_deg:.7f}, "
            f"{o.origin_lon_deg:.7f} (lat, lon), headings from true north"
        )

    def as_dict(self) -> dict:
        return {
            "crs": self.crs_name,
            "north": "grid" if self.crs else "true",
            **({} if self.crs else self.local.as_dict()),
        }
