"""A place a command works at (a home, a target, a landing zone, a prior) lies on its map.

A coordinate typed in the wrong frame (degrees for an EPSG:28992 map, a local position
for another city) lands kilometres away, where the map says nothing; it is refused by
name before anything is planned or checked there.
"""

from __future__ import annotations

import shapely

from planning.city.model import City
from planning.errors import InputError

MAX_OFF_MAP_M = 2_000.0


def check_near_map(city: City, xy, where: str, max_off_m: float = MAX_OFF_MAP_M) -> None:
    """Refuse ``xy`` (local metres) lying more than ``max_off_m`` beyond the map's bounds."""
    if not len(city):
        return
    off = shapely.box(*city.bounds_m).distance(shapely.Point(float(xy[0]), float(xy[1])))
    if off > max_off_m:
        raise InputError(f"{where} lies {off / 1000:,.1f} km off the map (at most {max_off_m / 1000:g} km)")
