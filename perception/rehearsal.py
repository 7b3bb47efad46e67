"""A rehearsal of the landing check, so the first real check in a process costs what a
warm one does.

The first check in a process paid 0.70 s against 0.08 s warm on a Delft airborne patch
(``benchmarks/landing_speed.py``): Open3D's import (0.54 s) inside the filter, the map's
spatial index built on first use, OpenCV's and the helper thread's first calls. None of
it depends on the scan. So before take-off (``vantage run``, the TUI's procedure)
``rehearse`` runs one whole check on a cloud drawn from the map's own roofs around the
perch; the real check then finds every library loaded, every index built and the helper
thread running. Not while the vehicle flies: the Open3D import holds the interpreter for
half a second, and the procedure's watch must answer at once then.
Drawing the cloud from the map, not from the simulator's LiDAR, keeps this on the
perception floor and needs nothing but the map the check already has.
"""

from __future__ import annotations

import time

import numpy as np
import shapely

from perception.pipeline import LandingCheckParams, check_landing
from planning.city.model import City

RADIUS_M = 20.0
SPACING_M = 0.4


def map_cloud(city: City, centre_xy, radius_m: float = RADIUS_M, spacing_m: float = SPACING_M) -> np.ndarray:
    """Points on a grid around ``centre_xy``: on each roof at its top, on the ground at 0."""
    cx, cy = (float(v) for v in centre_xy[:2])
    ticks = np.arange(-radius_m, radius_m, spacing_m)
    xs, ys = (a.ravel() for a in np.meshgrid(cx + ticks, cy + ticks))
    z = np.zeros(len(xs))
    point, building = city.tree.query(shapely.points(xs, ys), predicate="intersects")
    np.maximum.at(z, point, city.top_m[building])  # the tallest roof over a point
    return np.column_stack([xs, ys, z])


def rehearse(city: City, centre_xy, params: LandingCheckParams | None = None) -> float:
    """One whole check, its verdict thrown away; the seconds it took."""
    start = time.perf_counter()
    params = params or LandingCheckParams()
    xyz = map_cloud(city, centre_xy)
    cx, cy = (float(v) for v in centre_xy[:2])
    zone = np.array([[cx - 1, cy - 1], [cx + 1, cy - 1], [cx + 1, cy + 1], [cx - 1, cy + 1]])
    check_landing(xyz, city, [zone], (cx, cy), None, params)
    return time.perf_counter() - start
