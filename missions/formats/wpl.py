"""QGC WPL 110 ``.waypoints`` text files, as Mission Planner, MAVProxy and QGC exchange them.

One line per item, tab-separated: seq, current, frame, command, p1-p4, lat, lon, alt,
autocontinue. Line 0 is home (Mission Planner's convention); DO_JUMP's param1 is the
line number, so it is shifted by one against the mission's own 0-based seq.
"""

from __future__ import annotations

import math
from pathlib import Path

from missions.items import Mission, MissionItem, xy_from_params
from missions.mavlink_enums import mavlink
from planning.atomic_file import write_text_atomic
from planning.errors import InputError

HEADER = "QGC WPL 110"


def _fmt(v: float) -> str:
    return "nan" if math.isnan(v) else f"{v:.8f}"


def write_waypoints(path: Path, mission: Mission) -> None:
    if mission.type_name != "mission":
        raise InputError(f"{path}: .waypoints holds flight plans only; save a {mission.type_name} as .plan")
    home = mission.planned_home
    lines = [
        HEADER,
        "\t".join(
            ["0", "1", "0", "16", *(["0.00000000"] * 4), _fmt(home[0]), _fmt(home[1]), _fmt(home[2]), "1"]
        ),
    ]
    for seq, it in enumerate(mission.items, start=1):
        p1 = it.param1 + 1 if it.command == mavlink.MAV_CMD_DO_JUMP else it.param1
        x, y = (it.lat_deg, it.lon_deg) if it.is_global else (float(it.x), float(it.y))
        lines.append(
            "\t".join(
                [
                    str(seq),
                    "0",
                    str(it.frame),
                    str(it.command),
                    _fmt(p1),
                    _fmt(it.param2),
                    _fmt(it.param3),
                    _fmt(it.param4),
                    _fmt(x),
                    _fmt(y),
                    _fmt(it.z),
                    str(int(it.autocontinue)),
                ]
            )
        )
    write_text_atomic(path, "\n".join(lines) + "\n")


def read_waypoints(path: Path) -> Mission:
    text = path.read_text(encoding="utf-8", errors="replace").splitlines()
    if not text or not text[0].startswith("QGC WPL"):
        raise InputError(f"{path}: not a QGC WPL file (first line must be 'QGC WPL 110')")
    rows = []
    for n, line in enumerate(text[1:], start=2):
        if not line.strip():
            continue
        f = line.split("\t") if "\t" in line else line.split()
        if len(f) != 12:
            raise InputError(f"{path}: line {n} has {len(f)} fields, expected 12")
        try:
            rows.append((int(f[0]), int(f[2]), int(f[3]), [float(v) for v in f[4:11]], int(float(f[11]))))
        except ValueError:
            raise InputError(f"{path}: line {n} has a field that is not a number") from None
    if not rows:
        return Mission(())
    home_row, rest = rows[0], rows[1:]
    home = (home_row[3][4], home_row[3][5], home_row[3][6])
    items = []
    for seq, frame, command, v, auto in rest:
        p1 = v[0] - 1 if command == mavlink.MAV_CMD_DO_JUMP else v[0]
        x, y = xy_from_params(command, frame, v[4], v[5], f"{path}: line {seq + 2}")
        try:
            items.append(MissionItem(command, frame, p1, v[1], v[2], v[3], x, y, v[6], bool(auto)))
        except InputError as exc:
            raise InputError(f"{path}: line {seq + 2}: {exc}") from None
    return Mission(tuple(items), home=home)
