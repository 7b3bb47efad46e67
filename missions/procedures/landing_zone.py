"""The landing zone preselected for a perch: a square on the roof, centred on the spot,
aligned with the nearest roof edge (so its sides run along the parapet it stares over)."""

from __future__ import annotations

import itertools

import numpy as np
import shapely

from planning.city.model import City


def zone_for_perch(city: City, building_index: int, spot_xy, side_m: float) -> np.ndarray:
    """(4, 2) corners, counter-clockwise, in the map frame."""
    ring = np.asarray(city.footprints[building_index].exterior.coords)[:, :2]
    p = shapely.Point(*spot_xy)
    best, angle = np.inf, 0.0
    for a, b in itertools.pairwise(ring):
        d = shapely.LineString([a, b]).distance(p)
        if d < best and np.hypot(*(b - a)) > 1e-6:
            best, angle = d, float(np.arctan2(b[1] - a[1], b[0] - a[0]))
    u = np.array([np.cos(angle), np.sin(angle)]) * side_m / 2
    v = np.array([-u[1], u[0]])
    c = np.asarray(spot_xy, float)[:2]
    return np.array([c - u - v, c + u - v, c + u + v, c - u + v])
