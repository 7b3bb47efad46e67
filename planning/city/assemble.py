"""From raw footprints with heights to a ``City``: repair, orient, parts over outlines, project.

Shared by every loader so that OSM XML, PBF and GeoJSON give the same model for the
same buildings.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from planning.city.heights import HeightRules, heights_from_tags, parse_number, roof_slope_deg
from planning.city.model import Building, City, LoadReport
from planning.errors import InputError
from planning.geo import LocalFrame

MIN_FOOTPRINT_AREA_M2 = 1.0


@dataclass
class RawBuilding:
    """One source feature before cleaning: geometry in source coordinates and its tags."""

    id: str
    geometry: object  # shapely geometry, source coordinates
    tags: Mapping[str, str]
    is_part: bool = False
    is_outline_with_parts: bool = False
    heights: tuple[float, float, str] | None = None  # (base, top, source) if the source gave them
    extra: dict = field(default_factory=dict)


def _polygons(geometry) -> tuple[list[Polygon], bool]:
    """Polygonal parts of ``geometry`` after ``make_valid``, and whether it needed repair."""
    repaired = False
    if not geometry.is_valid:
        geometry = shapely.make_valid(geometry)
        repaired = True
    if isinstance(geometry, Polygon):
        parts = [geometry]
    elif isinstance(geometry, MultiPolygon):
        parts = list(geometry.geoms)
    else:
        parts = [g for g in getattr(geometry, "geoms", []) if isinstance(g, Polygon)]
        parts += [p for g in getattr(geometry, "geoms", []) if isinstance(g, MultiPolygon) for p in g.geoms]
    return [p for p in parts if not p.is_empty], repaired


def assemble_city(
    raws: Iterable[RawBuilding],
    to_local: Callable[[np.ndarray], np.ndarray] | None,
    frame: LocalFrame,
    report: LoadReport,
    rules: HeightRules = HeightRules(),
    name: str = "",
) -> City:
    """Clean, project (``to_local`` maps an (N, 2) array of source xy to local xy) and build."""
    buildings: list[Building] = []
    for raw in raws:
        report.features_read += 1
        if raw.is_outline_with_parts:
            report.outlines_replaced_by_parts += 1
            continue
        if raw.heights is None:
            h = heights_from_tags(raw.tags, rules)
            base, top, source, roof_h = h.base_m, h.top_m, h.source, h.roof_height_m
        else:
            base, top, source = raw.heights
            roof_h = raw.extra.get("roof_height_m", 0.0)
        if not (math.isfinite(top) and math.isfinite(base)) or top <= base:
            report.drop("height not above base (min_height >= height)")
            continue
        polys, repaired = _polygons(raw.geometry)
        if to_local is not None:
            polys = [shapely.transform(p, to_local) for p in polys]
        polys = [shapely.orient_polygons(p) for p in polys if p.area >= MIN_FOOTPRINT_AREA_M2]
        if not polys:
            report.drop("empty or degenerate footprint")
            continue
        report.repaired += int(repaired)
        report.count_height(source)
        shape = raw.tags.get("roof:shape", "flat") or "flat"
        angle = parse_number(raw.tags.get("roof:angle"))
        for k, poly in enumerate(polys):
            buildings.append(
                Building(
                    id=raw.id if len(polys) == 1 else f"{raw.id}#{k}",
                    footprint=poly,
                    base_m=float(base),
                    top_m=float(top),
                    roof_shape=shape,
                    roof_slope_deg=roof_slope_deg(shape, poly, roof_h, angle),
                    height_source=source,
                    is_part=raw.is_part,
                    name=raw.tags.get("name", ""),
                    tags=dict(raw.tags),
                )
            )
    buildings = _replace_outlines_by_parts(buildings, report)
    report.buildings = sum(not b.is_part for b in buildings)
    report.parts = sum(b.is_part for b in buildings)
    if not buildings:
        raise InputError(f"{report.source}: no buildings found")
    return City(buildings=tuple(buildings), frame=frame, report=report, name=name)


def _replace_outlines_by_parts(buildings: list[Building], report: LoadReport) -> list[Building]:
    """Drop every outline that contains a part (Simple 3D Buildings: parts replace it)."""
    parts = [b for b in buildings if b.is_part]
    outlines = [b for b in buildings if not b.is_part]
    if not parts or not outlines:
        return buildings
    tree = shapely.STRtree([b.footprint for b in outlines])
    points = shapely.point_on_surface([p.footprint for p in parts])
    _, outline_idx = tree.query(points, predicate="within")
    replaced = set(outline_idx.tolist())
    report.outlines_replaced_by_parts += len(replaced)
    return [b for i, b in enumerate(outlines) if i not in replaced] + parts


def frame_at_centre(lonlat_bounds: np.ndarray) -> LocalFrame:
    """A frame at the centre of (minx, miny, maxx, maxy) rows of lon/lat bounds."""
    b = np.asarray(lonlat_bounds, float).reshape(-1, 4)
    lon = (np.nanmin(b[:, 0]) + np.nanmax(b[:, 2])) / 2.0
    lat = (np.nanmin(b[:, 1]) + np.nanmax(b[:, 3])) / 2.0
    return LocalFrame(float(lat), float(lon))
