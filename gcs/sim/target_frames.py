"""Where a position the GCS sent is, in the simulator's (true) map frame: a mission item,
a global target in one of MAVLink's altitude frames, or a local setpoint in one of the
local frames. Positions go through the vehicle's estimate, so GPS-denied the vehicle flies
where its drifted estimate puts them, as a real one does."""

from __future__ import annotations

import math

import numpy as np

from gcs.mavlink import mavlink
from gcs.sim.estimate import Estimate
from gcs.sim.kinematics import Kinematics
from gcs.sim.world import SimWorld
from missions.items import MissionItem

M = mavlink
LOCAL_FRAMES = {M.MAV_FRAME_LOCAL_NED, M.MAV_FRAME_LOCAL_OFFSET_NED, M.MAV_FRAME_BODY_OFFSET_NED}
GLOBAL_RELATIVE = {M.MAV_FRAME_GLOBAL_RELATIVE_ALT, M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT}
GLOBAL_TERRAIN = {M.MAV_FRAME_GLOBAL_TERRAIN_ALT, M.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT}


class UnsupportedFrame(ValueError):
    """A setpoint in a frame the simulator does not fly (named in the message)."""


class TargetFrames:
    def __init__(self, estimate: Estimate, world: SimWorld, kin: Kinematics) -> None:
        self.estimate, self.world, self.kin = estimate, world, kin

    def mission_item(self, item: MissionItem) -> np.ndarray | None:
        """A mission item's position as the vehicle will fly it (None: it has none, or
        there is no origin yet to place it)."""
        if item.frame in LOCAL_FRAMES:
            return self.estimate.map_from_local(np.array([item.y / 1e4, item.x / 1e4, -item.z]))
        if not item.is_global:
            return None
        return self.global_target(
            item.lat_deg, item.lon_deg, item.z, item.frame, positioned=item.has_position
        )

    def global_target(
        self, lat: float, lon: float, alt: float, frame: int, positioned: bool = True
    ) -> np.ndarray | None:
        """lat, lon (or here, when not ``positioned``) at ``alt`` in ``frame``'s datum."""
        if positioned:
            p = self.estimate.map_from_global(lat, lon, self.estimate.home_amsl_m)
            if p is None:
                return None
        else:
            p = self.kin.position_m.copy()
        p = np.array(p, float)
        if frame in GLOBAL_RELATIVE:
            p[2] = self.estimate.home_m[2] + alt
        elif frame in GLOBAL_TERRAIN:
            p[2] = self.world.terrain_m(p[0], p[1]) + alt
        else:
            p[2] = alt - self.estimate.map_frame.origin_alt_m
        return p

    def local_setpoint(self, frame: int, ned_m: np.ndarray) -> np.ndarray:
        """A SET_POSITION_TARGET_LOCAL_NED position in the map frame; raises
        ``UnsupportedFrame`` for a frame other than LOCAL_NED, LOCAL_OFFSET_NED, BODY_OFFSET_NED."""
        n, e, d = (float(v) for v in ned_m)
        if frame == M.MAV_FRAME_LOCAL_NED:
            local = np.array([e, n, -d])
        elif frame == M.MAV_FRAME_LOCAL_OFFSET_NED:
            local = self.estimate.local_from_map(self.kin.position_m) + np.array([e, n, -d])
        elif frame == M.MAV_FRAME_BODY_OFFSET_NED:
            h = math.radians(self.estimate.local_heading_deg(self.kin.heading_deg))
            east = n * math.sin(h) + e * math.cos(h)
            north = n * math.cos(h) - e * math.sin(h)
            local = self.estimate.local_from_map(self.kin.position_m) + np.array([east, north, -d])
        else:
            raise UnsupportedFrame(f"Guided: frame {frame} not supported")
        return self.estimate.map_from_local(local)
