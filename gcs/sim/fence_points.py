"""The older fence protocol (FENCE_POINT / FENCE_FETCH_POINT), as ArduPlane 4.0 keeps it.

Points are stored as ArduPilot stores them (degE7 integers) and sent back as float32; a
point whose ``count`` is not FENCE_TOTAL, or whose index is past it, is ignored, as the
firmware does. The simulator serves this protocol when configured as that firmware
(``SimConfig.legacy_fence``); its mission store then refuses fences with
MAV_MISSION_UNSUPPORTED, which is how a ground station learns to use this one.
"""

from __future__ import annotations

from gcs.sim.param_server import ParamServer


class FencePointStore:
    def __init__(self, conn, params: ParamServer) -> None:
        self.conn, self.params = conn, params
        self.points: dict[int, tuple[int, int]] = {}

    def total(self) -> int:
        return int(self.params["FENCE_TOTAL"])

    def handle(self, msg) -> bool:
        kind = msg.get_type()
        if kind not in ("FENCE_POINT", "FENCE_FETCH_POINT"):
            return False
        if getattr(msg, "target_system", 0) not in (0, self.conn.mav.srcSystem):
            return True
        total = self.total()
        if kind == "FENCE_POINT":
            if msg.count == total and 0 <= msg.idx < total:
                self.points[msg.idx] = (round(msg.lat * 1e7), round(msg.lng * 1e7))
        elif 0 <= msg.idx < total:
            lat, lon = self.points.get(msg.idx, (0, 0))
            self.conn.mav.fence_point_send(0, 0, msg.idx, total, lat / 1e7, lon / 1e7)
        return True

    def polygon(self) -> list[tuple[float, float]]:
        """The inclusion polygon (lat, lon) without its return point and closing vertex."""
        n = self.total()
        return [
            (self.points[i][0] / 1e7, self.points[i][1] / 1e7) for i in range(1, n - 1) if i in self.points
        ]
