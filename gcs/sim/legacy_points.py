"""The older fence and rally protocols (FENCE_POINT / RALLY_POINT with their FETCH
requests), as ArduPlane 4.0 keeps its fence and ArduPilot before 4.0 its rally points.

Points are stored as ArduPilot stores them (degE7 integers; a fence point sent back as
float32, a rally point with its altitude in whole metres); a point whose ``count`` is not
the list's length parameter (FENCE_TOTAL / RALLY_TOTAL), or whose index is past it, is
ignored, as the firmware does. The simulator serves these when configured as such
firmware (``SimConfig.legacy_fence`` / ``legacy_rally``); its mission store then refuses
that type with MAV_MISSION_UNSUPPORTED, which is how a ground station learns to use them.
"""

from __future__ import annotations

from gcs.sim.param_server import ParamServer


class LegacyPointStore:
    """One list (fence or rally) of the older protocol."""

    def __init__(self, conn, params: ParamServer, fence: bool) -> None:
        self.conn, self.params, self.fence = conn, params, fence
        self.kind = "FENCE_POINT" if fence else "RALLY_POINT"
        self._fetch = "FENCE_FETCH_POINT" if fence else "RALLY_FETCH_POINT"
        self._total = "FENCE_TOTAL" if fence else "RALLY_TOTAL"
        self.points: dict[int, tuple[int, int, int]] = {}  # idx -> lat e7, lon e7, alt m

    def total(self) -> int:
        return int(self.params[self._total])

    def handle(self, msg) -> bool:
        kind = msg.get_type()
        if kind not in (self.kind, self._fetch):
            return False
        if getattr(msg, "target_system", 0) not in (0, self.conn.mav.srcSystem):
            return True
        total = self.total()
        if kind == self.kind:
            if msg.count == total and 0 <= msg.idx < total:
                if self.fence:
                    self.points[msg.idx] = (round(msg.lat * 1e7), round(msg.lng * 1e7), 0)
                else:
                    self.points[msg.idx] = (msg.lat, msg.lng, msg.alt)
        elif 0 <= msg.idx < total:
            lat, lon, alt = self.points.get(msg.idx, (0, 0, 0))
            if self.fence:
                self.conn.mav.fence_point_send(0, 0, msg.idx, total, lat / 1e7, lon / 1e7)
            else:
                self.conn.mav.rally_point_send(0, 0, msg.idx, total, lat, lon, alt, 0, 0, 0)
        return True
