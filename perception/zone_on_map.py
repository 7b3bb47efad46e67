"""Whether the map and the scan agree that a zone is on a roof: the last check before a
verdict, once the match has put the zone into the scan.

A match can be right while the map is out of date at the very spot: a building added
since the survey (the scan shows a roof where the map has none) or one taken down (the
map's roof is not in the scan). The zone's verdict would then judge a roof the operator
never chose, or the ground where they chose a roof; either way the map cannot vouch for
the zone, so it is refused, naming which.
"""

from __future__ import annotations

import numpy as np
import shapely

from planning.city.model import City

ON_GROUND_M = 1.0  # a zone's surface this close to the scan's ground is on the ground


def map_disagreement(
    city: City, zone_map: np.ndarray, surface_z_m: float, ground_z_m: float, roof_min_m: float
) -> str | None:
    """Why the map and the scan disagree at the zone (None: they agree, or cannot tell).

    ``surface_z_m`` is the zone's surface in the scan and ``ground_z_m`` the scan's ground,
    both in the cloud's frame; ``roof_min_m`` is how high a roof stands at least (the
    altitude band's floor)."""
    if not np.isfinite(surface_z_m):
        return None
    zone = shapely.Polygon(np.asarray(zone_map, float)[:, :2])
    on_map = len(city.tree.query(zone.centroid, predicate="intersects")) > 0
    height = surface_z_m - ground_z_m
    if not on_map and height >= roof_min_m:
        return (
            f"the scan shows a roof {height:.1f} m above the ground at the zone where the map has "
            "no building: the map is out of date here"
        )
    if on_map and height < ON_GROUND_M:
        return "the map's roof at the zone is not in the scan (ground there): the map is out of date here"
    return None
