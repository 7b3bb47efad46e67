"""Fences and rally points for firmware that keeps them outside the mission protocol.

ArduPlane 4.0 (and every ArduPilot before 4.0, and ArduCopter before 3.7) answers a
fence upload in the mission protocol with MAV_MISSION_UNSUPPORTED: its fence is a list
of FENCE_POINTs whose length is the parameter FENCE_TOTAL, and its rally points are
RALLY_POINTs counted by RALLY_TOTAL. Neither has an acknowledgement, so each point is
read back with FENCE_FETCH_POINT / RALLY_FETCH_POINT, which is also how MAVProxy's
``fence`` and ``rally`` modules and Mission Planner check them.

The fence's layout on those firmware: point 0 is the return point, points 1..N the one
inclusion polygon, point N+1 the first vertex again to close it. The older protocol
cannot hold exclusion zones or circles; such a fence is refused before anything is sent
(``inclusion_only`` makes the polygon-only fence an operator may choose instead). While
the points are replaced the fence's action is set to none (a half-written fence must not
trigger a breach), and restored afterwards, as MAVProxy does.

Written here because pymavlink has the messages but no client, and MAVProxy's modules
are GPL and cannot be imported.
"""

from __future__ import annotations

import threading
import time

import numpy as np
import shapely

from gcs.link import Link, VehicleInfo
from gcs.mavlink import mavlink
from gcs.params import ParamClient, ParamError
from gcs.rtt import RttEstimator
from gcs.transfer_errors import TransferCancelled, TransferRejected, TransferTimeout
from missions.items import Mission, MissionItem, deg_e7, fence_polygon_vertex, rally_point

FETCH_TIMEOUT_S = 1.0
FENCE_ACTION_NONE = 0


class LegacyPointError(TransferRejected):
    """The vehicle cannot hold this fence or rally list, or kept other points."""


def _f32_close(a: float, b: float) -> bool:
    # the point went out as a float32, was stored as degE7 and came back as a float32
    return abs(a - b) <= 2 * float(np.spacing(np.float32(abs(a)))) + 1e-7


def inclusion_only(fence: Mission) -> Mission:
    """The fence without its exclusion zones and circles (what FENCE_POINT can hold)."""
    keep = (mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION, mavlink.MAV_CMD_NAV_FENCE_RETURN_POINT)
    return fence.with_items(i for i in fence.items if i.command in keep)


def _fence_points(fence: Mission) -> list[tuple[float, float]]:
    """(lat, lon) as FENCE_POINT carries them: return point, polygon, closing vertex."""
    polygon = [i for i in fence.items if i.command == mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION]
    other = [
        i.name
        for i in fence.items
        if i.command
        not in (mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION, mavlink.MAV_CMD_NAV_FENCE_RETURN_POINT)
    ]
    if other:
        kinds = ", ".join(sorted({n.removeprefix("NAV_FENCE_").lower() for n in other}))
        raise LegacyPointError(
            f"this vehicle keeps its fence as FENCE_POINTs (one inclusion polygon and a return point); "
            f"the fence's {len(other)} other items ({kinds}) cannot be stored: nothing was sent "
            "(--fence-inclusion-only uploads the polygon alone)"
        )
    if polygon and len(polygon) != int(polygon[0].param1):
        raise LegacyPointError(
            "this vehicle's FENCE_POINT protocol holds one inclusion polygon; the fence has several"
        )
    if not polygon:
        return []
    ring = [(i.lat_deg, i.lon_deg) for i in polygon]
    ret = next((i for i in fence.items if i.command == mavlink.MAV_CMD_NAV_FENCE_RETURN_POINT), None)
    if ret is not None:
        home = (ret.lat_deg, ret.lon_deg)
    else:
        c = shapely.Polygon([(lon, lat) for lat, lon in ring]).centroid
        home = (c.y, c.x)
    return [home, *ring, ring[0]]


class PointClient:
    """FENCE_POINT or RALLY_POINT transfer for one vehicle (``mission_type`` picks which)."""

    def __init__(self, link: Link, target: VehicleInfo, mission_type: int, stall_timeout_s: float) -> None:
        self.link, self.target, self.mission_type = link, target, mission_type
        self.stall_timeout_s = stall_timeout_s
        self.params = ParamClient(link, target, stall_timeout_s)
        self.rtt = RttEstimator(FETCH_TIMEOUT_S / 4, FETCH_TIMEOUT_S)
        self._retries = 0
        self.fence = mission_type == mavlink.MAV_MISSION_TYPE_FENCE
        if not self.fence and mission_type != mavlink.MAV_MISSION_TYPE_RALLY:
            raise ValueError("PointClient carries fences and rally points only")

    @property
    def protocol_name(self) -> str:
        return "FENCE_POINT" if self.fence else "RALLY_POINT"

    @property
    def retries(self) -> int:
        return self._retries + self.params.retries

    @property
    def _total_param(self) -> str:
        return "FENCE_TOTAL" if self.fence else "RALLY_TOTAL"

    # --- one point ------------------------------------------------------------------------
    def _send_point(self, idx: int, count: int, point) -> None:
        t = self.target
        if self.fence:
            lat, lon = point
            msg = self.link.mav.fence_point_encode(t.system_id, t.component_id, idx, count, lat, lon)
        else:
            lat, lon, alt = point
            msg = self.link.mav.rally_point_encode(
                t.system_id, t.component_id, idx, count, deg_e7(lat), deg_e7(lon), round(alt), 0, 0, 0
            )
        self.link.send(msg)

    def _fetch(self, idx: int, cancel) -> tuple:
        kind = "FENCE_POINT" if self.fence else "RALLY_POINT"
        sub = self.link.subscribe({kind})
        t = self.target
        encode = (
            self.link.mav.fence_fetch_point_encode if self.fence else self.link.mav.rally_fetch_point_encode
        )
        try:
            started = time.monotonic()
            sends = 0
            while True:
                if cancel is not None and cancel.is_set():
                    raise TransferCancelled(f"{kind} transfer cancelled by the operator")
                if time.monotonic() - started > self.stall_timeout_s:
                    raise TransferTimeout(
                        f"no {kind} {idx} from vehicle {t.system_id} in {self.stall_timeout_s:g} s "
                        f"({sends} requests)"
                    )
                self.link.send(encode(t.system_id, t.component_id, idx))
                sent_at = time.monotonic()
                sends += 1
                if sends > 1:
                    self._retries += 1
                deadline = sent_at + self.rtt.timeout_s
                while (left := deadline - time.monotonic()) > 0:
                    msg = sub.get(left)
                    if msg is None or msg.get_srcSystem() != t.system_id or msg.idx != idx:
                        continue
                    if sends == 1:
                        self.rtt.sample(time.monotonic() - sent_at)
                    if self.fence:
                        return (float(msg.lat), float(msg.lng))
                    return (msg.lat / 1e7, msg.lng / 1e7, float(msg.alt))
                self.rtt.on_timeout()
        finally:
            self.link.unsubscribe(sub)

    def _same(self, sent, got) -> bool:
        if self.fence:
            return all(_f32_close(a, b) for a, b in zip(sent, got, strict=True))
        lat, lon, alt = sent
        return (deg_e7(lat), deg_e7(lon), round(alt)) == (deg_e7(got[0]), deg_e7(got[1]), round(got[2]))

    # --- whole lists ----------------------------------------------------------------------
    def _points(self, mission: Mission) -> list[tuple]:
        if self.fence:
            return _fence_points(mission)
        return [(i.lat_deg, i.lon_deg, i.z) for i in mission.items]

    def upload(self, mission: Mission, *, verify: bool = True, progress=None, cancel=None) -> bool:
        """Replace the vehicle's points; each is read back (the protocol has no other
        acknowledgement), so a completed upload is always verified: returns True."""
        points = self._points(mission)  # refuses what the protocol cannot hold, before any send
        n = len(points)
        action = None
        if self.fence:
            action = self.params.get("FENCE_ACTION")
            if action != FENCE_ACTION_NONE:
                self.params.set("FENCE_ACTION", FENCE_ACTION_NONE)
        try:
            self.params.set(self._total_param, n)
            for idx, point in enumerate(points):
                # a lost point is found by its read-back and sent again
                for _ in range(1 + int(self.stall_timeout_s / FETCH_TIMEOUT_S)):
                    self._send_point(idx, n, point)
                    if self._same(point, self._fetch(idx, cancel)):
                        break
                    self._retries += 1
                else:
                    raise LegacyPointError(f"{self.protocol_name} {idx}: the vehicle keeps another point")
                if progress is not None:
                    progress("upload", idx + 1, n)
            total = self.params.get(self._total_param)
            if int(total) != n:
                raise LegacyPointError(f"{self._total_param} reads {total:g} after the upload, {n} were sent")
        except ParamError as exc:
            raise TransferTimeout(str(exc)) from None
        finally:
            if action is not None and action != FENCE_ACTION_NONE:
                self.params.set("FENCE_ACTION", action)
        return True

    def download(self, *, progress=None, cancel: threading.Event | None = None) -> Mission:
        try:
            n = int(self.params.get(self._total_param))
        except ParamError as exc:
            raise TransferTimeout(str(exc)) from None
        points = []
        for idx in range(n):
            points.append(self._fetch(idx, cancel))
            if progress is not None:
                progress("download", idx + 1, n)
        if not self.fence:
            return Mission(tuple(rally_point(*p) for p in points), self.mission_type)
        if n < 4:  # return point, three vertices at least (the closing one is implied)
            return Mission((), self.mission_type)
        ring = points[1:-1]
        items: list[MissionItem] = [fence_polygon_vertex(lat, lon, len(ring)) for lat, lon in ring]
        ret_lat, ret_lon = points[0]
        items.append(
            MissionItem(
                mavlink.MAV_CMD_NAV_FENCE_RETURN_POINT,
                mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
                x=deg_e7(ret_lat),
                y=deg_e7(ret_lon),
            )
        )
        return Mission(tuple(items), self.mission_type)

    def clear(self) -> None:
        try:
            self.params.set(self._total_param, 0)
        except ParamError as exc:
            raise TransferTimeout(str(exc)) from None
