"""Missions as KML (Google Earth) and GeoJSON (QGIS): the flight path and each item."""

from __future__ import annotations

import json
from pathlib import Path
from xml.sax.saxutils import escape

from missions.items import Mission
from missions.mavlink_enums import mavlink
from planning.atomic_file import write_text_atomic

_ALT_MODE = {mavlink.MAV_FRAME_GLOBAL: "absolute", mavlink.MAV_FRAME_GLOBAL_INT: "absolute"}


def _positioned(mission: Mission):
    return [(seq, it) for seq, it in enumerate(mission.items) if it.has_position]


def write_geojson(path: Path, mission: Mission, name: str = "mission") -> None:
    pts = _positioned(mission)
    features = []
    if len(pts) >= 2:
        features.append(
            {
                "type": "Feature",
                "properties": {"name": name, "kind": "path"},
                "geometry": {
                    "type": "LineString",
                    "coordinates": [[it.lon_deg, it.lat_deg, it.z] for _, it in pts],
                },
            }
        )
    for seq, it in pts:
        features.append(
            {
                "type": "Feature",
                "properties": {"seq": seq, "command": it.name, "frame": it.frame, "alt_m": it.z},
                "geometry": {"type": "Point", "coordinates": [it.lon_deg, it.lat_deg, it.z]},
            }
        )
    write_text_atomic(path, json.dumps({"type": "FeatureCollection", "features": features}, indent=1) + "\n")


def write_kml(path: Path, mission: Mission, name: str = "mission") -> None:
    pts = _positioned(mission)
    mode = _ALT_MODE.get(pts[0][1].frame, "relativeToGround") if pts else "relativeToGround"
    coords = " ".join(f"{it.lon_deg:.8f},{it.lat_deg:.8f},{it.z:.2f}" for _, it in pts)
    marks = "\n".join(
        f"  <Placemark><name>{seq} {escape(it.name)}</name><Point><altitudeMode>{mode}</altitudeMode>"
        f"<coordinates>{it.lon_deg:.8f},{it.lat_deg:.8f},{it.z:.2f}</coordinates></Point></Placemark>"
        for seq, it in pts
    )
    doc = f"""<?xml version="1.0" encoding="UTF-8"?>
<kml xmlns="http://www.opengis.net/kml/2.2">
<Document>
  <name>{escape(name)}</name>
  <Style id="path"><LineStyle><color>ff0000ff</color><width>3</width></LineStyle></Style>
  <Placemark><name>{escape(name)} path</name><styleUrl>#path</styleUrl>
    <LineString><altitudeMode>{mode}</altitudeMode><coordinates>{coords}</coordinates></LineString>
  </Placemark>
{marks}
</Document>
</kml>
"""
    write_text_atomic(path, doc)
