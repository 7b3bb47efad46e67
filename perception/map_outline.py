"""The map's side of a match, prepared on a second core while the scan is filtered and outlined.

The fast matcher needs the map's roof outline around the prior (``perception.edges.
from_map``) and ICP's nearest-sample table of it (``matching.map_lookup``). Neither
depends on the scan's outline, only on how far it reaches from the scan's reference
point, and the points in the altitude band bound that before any filtering: the roofs,
and so their outline, are among them. So the check starts the map's side on a worker
thread first and filters and outlines the scan meanwhile. OpenCV's rasterizing and
distance transform and its Delaunay triangulation release the GIL, so the two
overlap on two cores (``benchmarks/landing_speed_ab.py`` measures the gain). A thread, not a
process: the city and the outline are shared, not copied, and the work is 20-50 ms.
"""

from __future__ import annotations

import time
from concurrent.futures import Future
from dataclasses import dataclass

import numpy as np

from perception.edges import OrientedEdges, from_map
from perception.matching import MatchParams, map_lookup
from perception.nearest_sample import NearestSample
from perception.second_core import helper
from planning.city.model import City
from planning.columns import row_norm

WINDOW_MARGIN_M = 2.0  # beyond the outline's reach, as the window always had


@dataclass(frozen=True)
class MapOutline:
    edges: OrientedEdges  # the map's roof outline in the window, pushed out by the eaves
    lookup: NearestSample | None  # None when the window holds no roof edge
    seconds: float  # how long it took on the worker


def needed_half_m(search_radius_m: float, points_xy: np.ndarray, reference_xy) -> float:
    """The half-side of the square around the prior that the map must cover for a scan
    whose outline lies among ``points_xy``, placed by ``reference_xy``."""
    reach = float(np.max(row_norm(points_xy - np.asarray(reference_xy, float))))
    return search_radius_m + reach + WINDOW_MARGIN_M


def build(
    city: City, prior_xy, half_m: float, band_m: tuple[float, float], overhang_m: float, p: MatchParams
) -> MapOutline:
    start = time.perf_counter()
    x, y = float(prior_xy[0]), float(prior_xy[1])
    edges = from_map(city, (x - half_m, y - half_m, x + half_m, y + half_m), p.map_sample_m, band_m)
    edges = edges.pushed_out(overhang_m)
    lookup = map_lookup(edges, p) if len(edges) else None
    return MapOutline(edges, lookup, time.perf_counter() - start)


class MapOutlineJob:
    """``build`` running on the check's helper thread (``perception.second_core``)."""

    def __init__(self, future: Future):
        self._future = future

    @classmethod
    def start(cls, city, prior_xy, half_m, band_m, overhang_m, p: MatchParams) -> MapOutlineJob:
        return cls(helper().submit(build, city, prior_xy, half_m, band_m, overhang_m, p))

    def result(self) -> MapOutline:
        """The outline (waiting for it); the worker's exception, if it raised."""
        return self._future.result()

    def cancel(self) -> None:
        """Drop it (a check that stops early); a build already running finishes unseen."""
        self._future.cancel()
