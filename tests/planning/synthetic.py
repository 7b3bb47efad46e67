"""Small synthetic cities for tests: rectangles (some rotated, some raised) in a local frame."""

from __future__ import annotations

import shapely
from shapely.affinity import rotate

from planning.city.model import Building, City
from planning.geo import LocalFrame

FRAME = LocalFrame(1.2865, 103.8542)


def box_building(
    i: int, x: float, y: float, w: float, d: float, top: float, base: float = 0.0, yaw_deg: float = 0.0
) -> Building:
    poly = rotate(shapely.box(x - w / 2, y - d / 2, x + w / 2, y + d / 2), yaw_deg, origin=(x, y))
    return Building(
        id=f"b{i}", footprint=shapely.orient_polygons(poly), base_m=base, top_m=top, is_part=base > 0
    )


def city_of(buildings) -> City:
    return City(buildings=tuple(buildings), frame=FRAME)
