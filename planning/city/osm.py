"""OpenStreetMap XML (.osm, .osm.bz2, .osm.gz) and PBF (.osm.pbf) -> ``City``, through osmium.

osmium assembles areas from closed ways and multipolygon relations, which is where most
hand-written OSM readers go wrong (inner rings, split outer rings).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import osmium
import shapely

from planning.city.assemble import RawBuilding, assemble_city, frame_at_centre
from planning.city.heights import HeightRules
from planning.city.model import City, LoadReport
from planning.errors import InputError
from planning.geo import LocalFrame


def _is_yes(value: str | None) -> bool:
    return value is not None and value not in ("no", "false", "0")


def read_osm_buildings(path: Path) -> list[RawBuilding]:
    """Every building and building:part area of an OSM file, in lon/lat.

    osmium refuses to assemble a self-intersecting ring; such closed building ways are
    kept as raw rings here so that the assembler can repair them (and count it).
    """
    wkb = osmium.geom.WKBFactory()
    raws: list[RawBuilding] = []
    closed_ways: dict[int, tuple[dict, list[tuple[float, float]]]] = {}
    assembled: set[int] = set()
    try:
        processor = (
            osmium.FileProcessor(str(path))
            .with_areas()
            .with_locations()
            .with_filter(osmium.filter.KeyFilter("building", "building:part"))
        )
        for obj in processor:
            if obj.is_way() and obj.is_closed() and len(obj.nodes) >= 4:
                try:
                    ring = [(n.lon, n.lat) for n in obj.nodes]
                except osmium.InvalidLocationError:
                    continue
                closed_ways[obj.id] = ({t.k: t.v for t in obj.tags}, ring)
                continue
            if not obj.is_area():
                continue
            tags = {t.k: t.v for t in obj.tags}
            is_part = _is_yes(tags.get("building:part"))
            if not is_part and not _is_yes(tags.get("building")):
                continue
            try:
                geometry = shapely.from_wkb(wkb.create_multipolygon(obj))
            except RuntimeError:
                if obj.from_way():
                    continue  # rebuilt below from the way's own ring, and repaired
                geometry = shapely.Polygon()
            if obj.from_way():
                assembled.add(obj.orig_id())
            kind = "w" if obj.from_way() else "r"
            raws.append(RawBuilding(f"{kind}{obj.orig_id()}", geometry, tags, is_part=is_part))
    except RuntimeError as exc:
        raise InputError(f"{path}: not a readable OSM file ({exc})") from None
    for way_id, (tags, ring) in closed_ways.items():
        if way_id in assembled:
            continue
        is_part = _is_yes(tags.get("building:part"))
        if is_part or _is_yes(tags.get("building")):
            raws.append(RawBuilding(f"w{way_id}", shapely.Polygon(ring), tags, is_part=is_part))
    return raws


def load_osm(path: Path, frame: LocalFrame | None = None, rules: HeightRules = HeightRules()) -> City:
    raws = read_osm_buildings(path)
    if not raws:
        raise InputError(f"{path}: no buildings found")
    bounds = shapely.bounds([r.geometry for r in raws if not r.geometry.is_empty])
    frame = frame or frame_at_centre(bounds)

    def to_local(xy: np.ndarray) -> np.ndarray:
        return frame.to_local(xy[:, 1], xy[:, 0])[:, :2]

    report = LoadReport(source=str(path))
    return assemble_city(raws, to_local, frame, report, rules, name=path.name)
