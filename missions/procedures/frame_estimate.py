"""The GCS's estimate of how the vehicle's local frame sits in the map frame.

Before a match it is nominal: the local origin at home, no rotation (what a GPS vehicle
has, and what a GPS-denied one believes). After an accepted match it is the match's
transform: map = scale R(yaw) local + t (``MatchResult``). Heights are not matched: the
local z is the map z less home's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planning.geo import rotate_deg


@dataclass(frozen=True)
class FrameEstimate:
    x_m: float
    y_m: float
    yaw_deg: float = 0.0
    scale: float = 1.0
    home_z_m: float = 0.0
    matched: bool = False

    @classmethod
    def nominal(cls, home_map_m) -> FrameEstimate:
        h = np.asarray(home_map_m, float)
        return cls(float(h[0]), float(h[1]), 0.0, 1.0, float(h[2]))

    @classmethod
    def from_match(cls, match, home_z_m: float) -> FrameEstimate:
        return cls(match.x_m, match.y_m, match.yaw_deg, match.scale, home_z_m, True)

    def to_local(self, p_map) -> np.ndarray:
        p = np.asarray(p_map, float)
        xy = rotate_deg((p[:2] - [self.x_m, self.y_m])[None], -self.yaw_deg)[0] / self.scale
        return np.array([xy[0], xy[1], p[2] - self.home_z_m])

    def to_map(self, p_local) -> np.ndarray:
        p = np.asarray(p_local, float)
        xy = self.scale * rotate_deg(p[None, :2], self.yaw_deg)[0] + [self.x_m, self.y_m]
        return np.array([xy[0], xy[1], p[2] + self.home_z_m])
