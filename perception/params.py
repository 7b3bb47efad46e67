"""Landing-check parameters; defaults are the thesis's chapter 4 values."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class FilterParams:
    """Sec. 4.3: altitude band 5-20 m, 16-neighbour PCA normals, 45 degree slope, clusters >= 80 points."""

    altitude_min_m: float = 5.0
    altitude_max_m: float = 20.0
    normal_neighbours: int = 16
    # a tilting line scanner samples densely along lines and sparsely across them; the
    # neighbourhood is bounded by a radius as in the thesis, so it spans several lines
    normal_radius_m: float = 1.5
    slope_max_deg: float = 45.0
    cluster_distance_m: float = 0.5
    cluster_min_points: int = 80


@dataclass(frozen=True)
class ContourParams:
    """Sec. 4.4: alpha-hull radius alpha_h = 2 m, raster resolution r_es = 0.1 m/pixel."""

    alpha_m: float = 2.0
    resolution_m: float = 0.1
    # boundary edges near the LiDAR's maximum range are where its coverage ends, not roof
    # outlines (the vehicle knows where it scanned from, in its own frame)
    coverage_margin_m: float = 1.5
