"""The copter mission that brings a UAV over its perch to scan: take off to a transit
altitude above the tallest building near the route (plus a margin), fly there, descend
vertically to the scan altitude (within the LiDAR's range of the roof) and hold.

The descent is its own leg, straight down over the perch, so that no diagonal from the
transit altitude can clip a building beside the roof.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from missions import items as mi
from missions.items import Mission
from planning.city.model import City
from planning.errors import NoSolutionError


@dataclass(frozen=True)
class PerchLeg:
    mission: Mission
    transit_z_m: float  # map frame
    scan_point_m: tuple[float, float, float]  # map frame, where it hovers to scan
    loiter_index: int  # index of the hold item in ``mission.items``


def transit_altitude_m(city: City, start_xy, end_xy, corridor_m: float, margin_m: float) -> float:
    """Map z that clears every roof within ``corridor_m`` of the straight route, by ``margin_m``."""
    route = shapely.LineString([tuple(start_xy[:2]), tuple(end_xy[:2])]).buffer(corridor_m)
    near = city.tree.query(route, predicate="intersects")
    tallest = float(city.top_m[near].max()) if len(near) else 0.0
    return tallest + margin_m


def perch_leg(
    city: City,
    home_m,
    perch_xy,
    roof_z_m: float,
    scan_height_m: float,
    corridor_m: float = 30.0,
    margin_m: float = 10.0,
    max_altitude_m: float = 400.0,
) -> PerchLeg:
    home = np.asarray(home_m, float)
    scan_z = roof_z_m + scan_height_m
    transit = max(transit_altitude_m(city, home, perch_xy, corridor_m, margin_m), scan_z)
    if transit - home[2] > max_altitude_m:
        raise NoSolutionError(
            f"the route to the perch needs {transit - home[2]:.0f} m above home, over the "
            f"{max_altitude_m:.0f} m ceiling"
        )
    frame = city.frame
    lat0, lon0, alt0 = (float(v) for v in frame.to_geodetic(home))
    lat, lon, _ = (float(v) for v in frame.to_geodetic(np.array([perch_xy[0], perch_xy[1], 0.0])))
    rel_transit, rel_scan = transit - home[2], scan_z - home[2]
    items = (
        mi.takeoff(lat0, lon0, rel_transit),
        mi.waypoint(lat, lon, rel_transit),
        mi.waypoint(lat, lon, rel_scan),
        mi.loiter_unlimited(lat, lon, rel_scan),
    )
    mission = Mission(items, home=(lat0, lon0, alt0))
    return PerchLeg(mission, transit, (float(perch_xy[0]), float(perch_xy[1]), scan_z), 3)
