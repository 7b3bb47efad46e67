"""Before flying: would a scan from this hover spot localize? The map answers.

The landing check can only be as certain as the roof outline a scan sees. A scan that
sees one straight wall slides along it; one that sees a rectangle's end has a twin turned
by 180 degrees at the other end. Both are refused in flight, after the vehicle has flown
there. The map predicts it: the outline the LiDAR must see from the spot, whatever its
heading (the cone of ``tilt_max_deg`` around the nadir, within range; the fan across the
track sees more), is matched against the map exactly as a scan would be. A spot whose
own predicted outline is refused (a rival pose, too little support, a slide) is a poor
perch to land from, and the procedure ranks it last.

The prediction is conservative about coverage (a real scan sees more than the cone) and
optimistic about everything else (no noise, no clutter, no map error), so it ranks
spots; the match in flight still decides.
"""

from __future__ import annotations

import numpy as np
import shapely

from perception.edges import OrientedEdges, from_map
from perception.match_result import MatchResult
from perception.matching import MatchParams, match_fast
from perception.scan_geometry import ScanGeometry
from planning.city.model import City

# the thesis's scanner, as a scan's geometry describes it: nodding this far either way
TILT_MAX_DEG = ScanGeometry.tilt_max_deg
RANGE_MAX_M = ScanGeometry.range_max_m


def predicted_outline(
    city: City,
    hover_xyz,
    band_m: tuple[float, float],
    sample_m: float = 0.1,
    tilt_max_deg: float = TILT_MAX_DEG,
    range_max_m: float = RANGE_MAX_M,
) -> OrientedEdges:
    """The map's roof-edge samples a LiDAR at ``hover_xyz`` sees whatever its heading."""
    x, y, _ = (float(v) for v in hover_xyz)
    r = range_max_m
    edges = from_map(city, (x - r, y - r, x + r, y + r), sample_m, band_m)
    return _seen_from(city, edges, hover_xyz, sample_m, tilt_max_deg, range_max_m)


def _seen_from(city, edges, hover_xyz, sample_m, tilt_max_deg, range_max_m) -> OrientedEdges:
    if not len(edges):
        return edges
    x, y, z = (float(v) for v in hover_xyz)
    # the roof each sample bounds: the highest footprint just inside it
    inside = shapely.points(edges.xy_m - edges.normal * sample_m)
    point_i, building_i = city.tree.query(inside, predicate="within")
    top = np.full(len(edges), -np.inf)
    np.maximum.at(top, point_i, city.top_m[building_i])
    depth = z - top
    horizontal = np.hypot(edges.xy_m[:, 0] - x, edges.xy_m[:, 1] - y)
    seen = (depth > 0) & (np.hypot(horizontal, depth) < range_max_m)
    seen &= horizontal <= depth * np.tan(np.radians(tilt_max_deg))
    return edges.subset(seen)


def predict_localization(
    city: City,
    hover_xyz,
    band_m: tuple[float, float],
    search_radius_m: float = 10.0,
    params: MatchParams = MatchParams(),
) -> MatchResult:
    """The match a scan from ``hover_xyz`` would get if it saw exactly what the map predicts."""
    x, y, _ = (float(v) for v in hover_xyz)
    r = search_radius_m + RANGE_MAX_M + 2.0
    ref = from_map(city, (x - r, y - r, x + r, y + r), params.map_sample_m, band_m)
    scan = _seen_from(city, ref, hover_xyz, params.map_sample_m, TILT_MAX_DEG, RANGE_MAX_M)
    return match_fast(scan, ref, (x, y), search_radius_m, (x, y), params)
