"""QGroundControl ``.plan`` files (JSON): mission, geofence and rally points.

Layout as QGC writes it (plan version 1, mission version 2): ``SimpleItem``s with
``params`` [p1..p7] (p5/p6 as degrees in global frames) and a ``doJumpId`` per item;
a DO_JUMP's param1 names the target's ``doJumpId``. Complex items (surveys) are QGC's
own and are refused with a clear message.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from missions.airframe import Airframe
from missions.autopilot import Autopilot
from missions.items import (
    Mission,
    MissionItem,
    fence_circle,
    fence_polygon_vertex,
    rally_point,
    xy_from_params,
)
from missions.mavlink_enums import mavlink
from planning.atomic_file import write_text_atomic
from planning.errors import InputError


def _json_number(v: float):
    return None if math.isnan(v) else v


def _param(v) -> float:
    return math.nan if v is None else float(v)


def item_to_json(item: MissionItem, jump_id: int) -> dict:
    p5, p6 = (item.lat_deg, item.lon_deg) if item.is_global else (float(item.x), float(item.y))
    params = [item.param1, item.param2, item.param3, item.param4, p5, p6, item.z]
    if item.command == mavlink.MAV_CMD_DO_JUMP:
        params[0] = item.param1 + 1  # seq -> doJumpId
    return {
        "type": "SimpleItem",
        "command": item.command,
        "frame": item.frame,
        "params": [_json_number(float(v)) for v in params],
        "autoContinue": bool(item.autocontinue),
        "doJumpId": jump_id,
    }


def write_plan(
    path: Path,
    missions: dict[str, Mission],
    firmware: Autopilot = Autopilot.PX4,
    vehicle: Airframe = Airframe.COPTER,
) -> None:
    mission = missions.get("mission") or Mission(())
    home = mission.planned_home
    doc = {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "Vantage",
        "mission": {
            "version": 2,
            "firmwareType": Autopilot(firmware).heartbeat_id,
            "vehicleType": Airframe(vehicle).mav_type,
            "cruiseSpeed": mission.meta.get("cruise_speed_m_s", 15),
            "hoverSpeed": mission.meta.get("hover_speed_m_s", 5),
            "plannedHomePosition": list(home),
            "items": [item_to_json(it, i + 1) for i, it in enumerate(mission.items)],
        },
        "geoFence": _fence_to_json(missions.get("fence")),
        "rallyPoints": {
            "version": 2,
            "points": [
                [it.lat_deg, it.lon_deg, it.z] for it in (missions.get("rally") or Mission((), 2)).items
            ],
        },
    }
    write_text_atomic(path, json.dumps(doc, indent=2, allow_nan=False) + "\n")


def _fence_to_json(fence: Mission | None) -> dict:
    polygons, circles = [], []
    items = list(fence.items) if fence else []
    i = 0
    while i < len(items):
        it = items[i]
        if it.command in (
            mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION,
            mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
        ):
            n = int(it.param1)
            polygons.append(
                {
                    "version": 1,
                    "inclusion": it.command == mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION,
                    "polygon": [[v.lat_deg, v.lon_deg] for v in items[i : i + n]],
                }
            )
            i += n
            continue
        if it.command in (
            mavlink.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION,
            mavlink.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION,
        ):
            circles.append(
                {
                    "version": 1,
                    "inclusion": it.command == mavlink.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION,
                    "circle": {"center": [it.lat_deg, it.lon_deg], "radius": it.param1},
                }
            )
        i += 1
    return {"version": 2, "polygons": polygons, "circles": circles}


def read_plan(path: Path) -> dict[str, Mission]:
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    if not isinstance(doc, dict) or doc.get("fileType") != "Plan":
        raise InputError(f"{path}: not a QGroundControl plan (fileType must be 'Plan')")
    m = doc.get("mission") or {}
    raw = m.get("items", [])
    if not isinstance(raw, list):
        raise InputError(f"{path}: mission.items must be a list")
    jump_ids: dict[int, int] = {}
    for seq, entry in enumerate(raw):
        if not isinstance(entry, dict):
            raise InputError(f"{path}: mission item {seq} is not an object")
        if entry.get("type") != "SimpleItem":
            raise InputError(
                f"{path}: mission item {seq} is a {entry.get('type')!r} (QGC complex item); "
                "only SimpleItem is supported, export it from QGC as simple waypoints"
            )
        if "doJumpId" in entry:
            jump_ids[int(entry["doJumpId"])] = seq
    items = []
    for seq, entry in enumerate(raw):
        where = f"{path}: mission item {seq}"
        params = entry.get("params")
        if not isinstance(params, list) or len(params) != 7:
            raise InputError(f"{where}: params must be a list of 7 values")
        try:
            p = [_param(v) for v in params]
            command, frame = int(entry["command"]), int(entry["frame"])
        except (KeyError, TypeError, ValueError):
            raise InputError(f"{where}: command, frame and params must be numbers") from None
        if command == mavlink.MAV_CMD_DO_JUMP:
            target = jump_ids.get(int(p[0]))
            if target is None:
                raise InputError(f"{where}: DO_JUMP to doJumpId {int(p[0])}, which no item has")
            p[0] = float(target)
        z = 0.0 if math.isnan(p[6]) else p[6]
        x, y = xy_from_params(command, frame, p[4], p[5], where)
        try:
            items.append(
                MissionItem(
                    command, frame, p[0], p[1], p[2], p[3], x, y, z, bool(entry.get("autoContinue", True))
                )
            )
        except InputError as exc:
            raise InputError(f"{path}: {exc}") from None
    home = m.get("plannedHomePosition")
    home_t = tuple(float(v) for v in home[:3]) if isinstance(home, list) and len(home) >= 3 else None
    out = {"mission": Mission(tuple(items), mavlink.MAV_MISSION_TYPE_MISSION, home=home_t)}
    fence_items = []
    gf = doc.get("geoFence") or {}
    for poly in gf.get("polygons", []):
        pts = poly.get("polygon", [])
        for lat, lon in pts:
            fence_items.append(fence_polygon_vertex(lat, lon, len(pts), bool(poly.get("inclusion", True))))
    for circ in gf.get("circles", []):
        c = circ.get("circle", {})
        lat, lon = c.get("center", [0, 0])
        fence_items.append(
            fence_circle(lat, lon, float(c.get("radius", 0)), bool(circ.get("inclusion", True)))
        )
    out["fence"] = Mission(tuple(fence_items), mavlink.MAV_MISSION_TYPE_FENCE)
    rally = [rally_point(*pt[:3]) for pt in (doc.get("rallyPoints") or {}).get("points", [])]
    out["rally"] = Mission(tuple(rally), mavlink.MAV_MISSION_TYPE_RALLY)
    return out
